// `tidewatch report`: the page refers only to files that exist, shows each run's key figures, escapes what
// it prints, and renders in headless Chromium (when Chromium is installed: scripts/install-deps.sh
// --with-browser).
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "report_page.hpp"
#include "support/cli_run.hpp"

namespace tidewatch::cli {
namespace {
namespace fs = std::filesystem;
using tidewatch::testing::run_cli;
using tidewatch::testing::run_cli_shell;

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ReportPage, RefersToExactlyTheCardsPathsAndEscapesText) {
  RunCard run;
  run.name = "a<b>&c";
  run.command = "tidewatch avoid \"x\"";
  run.video = "index_files/a.webm";
  run.poster = "index_files/a.jpg";
  run.files = {"a/frames.jsonl", "a/summary.json"};
  run.summary = {{"frames", 12}, {"valid_escape", 10}, {"stage_ms_median", {{"total", 0.666666}}}, {"problems", {1, 2}}};
  const std::string html = report_html("t & <u>", {run});
  EXPECT_EQ(referenced_paths(html),
            (std::vector<std::string>{"index_files/a.jpg", "index_files/a.webm", "a/frames.jsonl", "a/summary.json"}));
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_NE(html.find("a&lt;b&gt;&amp;c"), std::string::npos);
  EXPECT_NE(html.find("t &amp; &lt;u&gt;"), std::string::npos);
  EXPECT_EQ(key_figures(run.summary), (std::vector<std::pair<std::string, std::string>>{{"frames", "12"}, {"valid_escape", "10"}}));
  const auto all = summary_figures(run.summary);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[2], (std::pair<std::string, std::string>{"stage_ms_median.total", "0.6667"}));
  EXPECT_EQ(all[1], (std::pair<std::string, std::string>{"problems", "2 items"}));
}

class ReportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tidewatch::testing::fresh_temp_dir(std::string("report_") +
                                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    ASSERT_EQ(run_cli("avoid synthetic --frames 12 -q -o " + (dir_ / "runs" / "avoid").string()).code, 0);
    const auto r = run_cli("report " + (dir_ / "runs" / "avoid").string() + " -o " + (dir_ / "page" / "index.html").string());
    ASSERT_EQ(r.code, 0) << r.output;
    html_ = read_file(dir_ / "page" / "index.html");
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string html_;
};

TEST_F(ReportCli, EveryReferencedFileExists) {
  const auto paths = referenced_paths(html_);
  ASSERT_GE(paths.size(), 4u);  // the video, its still, and the run's files
  for (const std::string& p : paths) EXPECT_TRUE(fs::exists(dir_ / "page" / p)) << p;
  EXPECT_NE(html_.find("valid_escape"), std::string::npos);
  EXPECT_NE(html_.find("tidewatch avoid synthetic --frames 12"), std::string::npos);
}

TEST_F(ReportCli, RendersInHeadlessChromium) {
  if (!fs::exists("/usr/bin/chromium")) {
    GTEST_SKIP() << "no /usr/bin/chromium (scripts/install-deps.sh --with-browser installs it)";
  }
  const fs::path shot = dir_ / "shot.png";
  const auto r = run_cli_shell("timeout 90 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
                               "--no-first-run --disable-background-networking --disable-component-update "
                               "--disable-sync --user-data-dir=" + (dir_ / "chromium").string() +
                               " --window-size=1200,900 --screenshot=" + shot.string() + " file://" +
                               (dir_ / "page" / "index.html").string());
  ASSERT_EQ(r.code, 0) << r.output;
  const cv::Mat image = cv::imread(shot.string());
  ASSERT_FALSE(image.empty()) << "no screenshot: " << r.output;
  EXPECT_EQ(image.size(), cv::Size(1200, 900));
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0] + stddev[1] + stddev[2], 30.0) << "the page rendered blank";
}

}  // namespace
}  // namespace tidewatch::cli
