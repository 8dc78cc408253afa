// `tidewatch report RUN_DIR... -o PAGE.html [--title T] [--overwrite]`: one HTML page that shows each run
// of `avoid`, `detect`, `track` or `compare` (its annotated video as a WebM preview, its summary's figures,
// links to its files) and opens in a browser from the disk, without a server. The previews and stills go
// to PAGE_files/ beside the page. `make demo` ends with it.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "output_files.hpp"
#include "report_page.hpp"

namespace tidewatch::cli {
namespace {
namespace fs = std::filesystem;

struct ReportOptions {
  std::vector<std::string> runs;
  std::string page;
  std::string title = "tidewatch runs";
  int preview_width_px = 800;
  bool overwrite = false;
};

nlohmann::json read_summary(const fs::path& run) {
  const fs::path file = run / "summary.json";
  if (!fs::exists(file)) return nullptr;
  std::ifstream in(file);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw UserError(kExitInput, file.string() + ": not valid JSON: " + e.what());
  }
}

fs::path find_video(const fs::path& run) {
  for (const char* name : {"annotated.mp4", "compare.mp4"}) {
    if (fs::exists(run / name)) return run / name;
  }
  return {};
}

/// Writes `webm` (VP8, at most `width_px` wide) and `still` (the middle frame, JPEG) from `video`.
void make_preview(const fs::path& video, const fs::path& webm, const fs::path& still, int width_px) {
  cv::VideoCapture in(video.string(), cv::CAP_FFMPEG);
  if (!in.isOpened()) throw UserError(kExitInput, video.string() + ": cannot read the video");
  const double fps = in.get(cv::CAP_PROP_FPS) > 0 ? in.get(cv::CAP_PROP_FPS) : 10.0;
  const long count = static_cast<long>(in.get(cv::CAP_PROP_FRAME_COUNT));
  cv::VideoWriter out;
  cv::Mat frame, small;
  for (long i = 0; in.read(frame); ++i) {
    const double scale = std::min(1.0, static_cast<double>(width_px) / frame.cols);
    cv::resize(frame, small, cv::Size(), scale, scale, cv::INTER_AREA);
    if (!out.isOpened()) {
      out.open(partial_path(webm.string()), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('V', 'P', '8', '0'), fps,
               small.size(), true);
      if (!out.isOpened()) throw UserError(kExitOutput, webm.string() + ": cannot open a WebM (VP8) writer");
    }
    out.write(small);
    if (i == count / 2) write_image_atomic(still.string(), small);
  }
  if (!out.isOpened()) throw UserError(kExitInput, video.string() + ": the video has no frame");
  out.release();
  std::error_code ec;
  fs::rename(partial_path(webm.string()), webm, ec);
  if (ec) throw UserError(kExitOutput, webm.string() + ": cannot finalise: " + ec.message());
}

RunCard make_card(const fs::path& run, const fs::path& page_dir, const fs::path& files_dir, int width_px) {
  if (!fs::is_directory(run)) throw UserError(kExitInput, run.string() + ": not a run directory");
  RunCard card;
  card.name = fs::absolute(run).lexically_normal().filename().string();
  if (card.name.empty()) card.name = fs::absolute(run).lexically_normal().parent_path().filename().string();
  card.summary = read_summary(run);
  if (card.summary.is_object() && card.summary.contains("command") && card.summary["command"].is_string()) {
    card.command = card.summary["command"].get<std::string>();
    card.summary.erase("command");
  }
  const fs::path video = find_video(run);
  if (!video.empty()) {
    const fs::path webm = files_dir / (card.name + ".webm"), still = files_dir / (card.name + ".jpg");
    make_preview(video, webm, still, width_px);
    card.video = fs::relative(webm, page_dir).string();
    if (fs::exists(still)) card.poster = fs::relative(still, page_dir).string();
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(run)) {
    if (e.is_regular_file() && e.path().filename().string().front() != '.') files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) card.files.push_back(fs::relative(fs::absolute(f), fs::absolute(page_dir)).string());
  return card;
}

int run_report(const ReportOptions& o) {
  const fs::path page = fs::absolute(o.page);
  if (fs::exists(page) && !o.overwrite) throw UserError(kExitOutput, o.page + ": exists (pass --overwrite to replace it)");
  const fs::path page_dir = page.parent_path();
  const fs::path files_dir = page_dir / (page.stem().string() + "_files");
  std::error_code ec;
  fs::remove_all(files_dir, ec);
  make_output_subdir(page_dir.string(), files_dir.filename().string());
  std::vector<RunCard> cards;
  for (const std::string& run : o.runs) cards.push_back(make_card(fs::absolute(run), page_dir, files_dir, o.preview_width_px));
  write_file_atomic(page.string(), report_html(o.title, cards));
  std::cerr << "report: " << cards.size() << " runs -> " << o.page << "\n";
  return kExitOk;
}

const bool kRegistered = register_command([](CLI::App& app) {
  auto* sub = app.add_subcommand("report", "an HTML page of runs: annotated videos, summaries, files (no server needed)");
  auto o = std::make_shared<ReportOptions>();
  sub->add_option("runs", o->runs, "output directories of avoid / detect / track / compare")->required();
  sub->add_option("-o,--output", o->page, "the page to write, e.g. out/demo/index.html")->required();
  sub->add_option("--title", o->title, "the page's heading");
  sub->add_option("--preview-width", o->preview_width_px, "width of the video previews, px")->check(CLI::Range(64, 4096));
  sub->add_flag("--overwrite", o->overwrite, "replace an existing page");
  return [o]() { return run_report(*o); };
});

}  // namespace
}  // namespace tidewatch::cli
