#include <gtest/gtest.h>

#include <functional>

#include "tidewatch/core/params.hpp"

namespace tidewatch {
namespace {

struct Inner {
  double ratio = 0.5;
  int count = 3;
  void describe(ParamList& l) {
    l.add("ratio", &ratio, 0.0, 1.0, "1", "a ratio");
    l.add("count", &count, 1, 10, "1", "a count");
  }
};
struct Demo {
  Inner inner;
  bool flag = false;
  std::string mode = "a";
  std::vector<double> list = {1, 2, 3};
  void describe(ParamList& l) {
    {
      ScopedPrefix s(l, "inner");
      inner.describe(l);
    }
    l.add("flag", &flag, "a flag");
    l.add("mode", &mode, {"a", "b"}, "a mode");
    l.add("list", &list, -5, 5, 3, 6, "1", "a list");
  }
};

TEST(Params, SetParsesEachType) {
  Demo d;
  ParamList l = describe(d);
  l.set_assignment("inner.ratio=0.25");
  l.set_assignment("inner.count=7");
  l.set_assignment("flag=true");
  l.set_assignment("mode=b");
  l.set_assignment("list=[1, -2, 3.5, 4]");
  EXPECT_DOUBLE_EQ(d.inner.ratio, 0.25);
  EXPECT_EQ(d.inner.count, 7);
  EXPECT_TRUE(d.flag);
  EXPECT_EQ(d.mode, "b");
  EXPECT_EQ(d.list, (std::vector<double>{1, -2, 3.5, 4}));
}

TEST(Params, ErrorsNameKeyAndRange) {
  Demo d;
  ParamList l = describe(d);
  try {
    l.set_assignment("inner.ratio=1.5");
    FAIL() << "no throw";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("inner.ratio"), std::string::npos) << m;
    EXPECT_NE(m.find("[0, 1]"), std::string::npos) << m;
  }
  EXPECT_THROW(l.set_assignment("inner.count=2.5"), ConfigError);
  EXPECT_THROW(l.set_assignment("inner.nope=1"), ConfigError);
  EXPECT_THROW(l.set_assignment("mode=c"), ConfigError);
  EXPECT_THROW(l.set_assignment("flag=maybe"), ConfigError);
  EXPECT_THROW(l.set_assignment("list=[1,2]"), ConfigError);
  EXPECT_THROW(l.set_assignment("inner.ratio=nan"), ConfigError);
  EXPECT_THROW(l.set_assignment("noequals"), ConfigError);
  EXPECT_DOUBLE_EQ(d.inner.ratio, 0.5) << "a failed set must not change the value";
}

TEST(Params, YamlRoundTripThroughDump) {
  Demo d;
  d.inner.ratio = 0.125;
  d.mode = "b";
  d.list = {4, 5, -1, 2};
  const std::string text = describe(d).dump_yaml();
  Demo e;
  ParamList l = describe(e);
  l.load_yaml_text(text, "dump");
  EXPECT_DOUBLE_EQ(e.inner.ratio, 0.125);
  EXPECT_EQ(e.mode, "b");
  EXPECT_EQ(e.list, d.list);
}

TEST(Params, YamlUnknownKeyAndBadSyntaxAreErrors) {
  Demo d;
  ParamList l = describe(d);
  EXPECT_THROW(l.load_yaml_text("inner:\n  ratoi: 0.3\n", "f.yaml"), ConfigError);
  EXPECT_THROW(l.load_yaml_text("inner: [1, 2\n", "f.yaml"), ConfigError);
  EXPECT_THROW(l.load_yaml_file("/nonexistent/x.yaml"), ConfigError);
  EXPECT_NO_THROW(l.load_yaml_text("", "empty.yaml"));
}

TEST(Params, ValidateCatchesProgrammaticEdits) {
  Demo d;
  ParamList l = describe(d);
  EXPECT_NO_THROW(l.validate());
  d.inner.count = 99;
  EXPECT_THROW(l.validate(), ConfigError);
}

TEST(Params, PresetAppliesItsAssignmentsAndNamesTheChoicesWhenUnknown) {
  const std::vector<Preset> presets = {{"paper", "as published", {"inner.count=9", "mode=b"}}};
  Demo d;
  ParamList l = describe(d);
  apply_preset(l, presets, "default");
  apply_preset(l, presets, "");
  EXPECT_EQ(d.inner.count, 3);
  apply_preset(l, presets, "paper");
  EXPECT_EQ(d.inner.count, 9);
  EXPECT_EQ(d.mode, "b");
  try {
    apply_preset(l, presets, "papr");
    FAIL() << "an unknown preset was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("papr"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("default, paper"), std::string::npos) << e.what();
  }
}

TEST(Params, YamlDuplicateKeysAreErrorsNamingTheKeyAndLines) {
  Demo d;
  ParamList l = describe(d);
  try {
    l.load_yaml_text("inner:\n  ratio: 0.3\n  ratio: 0.4\n", "dup.yaml");
    FAIL() << "a duplicate key was accepted (ratio is now " << d.inner.ratio << ")";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("dup.yaml"), std::string::npos) << m;
    EXPECT_NE(m.find("inner.ratio"), std::string::npos) << m;
    EXPECT_NE(m.find("line 2"), std::string::npos) << m;
    EXPECT_NE(m.find("line 3"), std::string::npos) << m;
  }
  // The same section twice, and a nested key given again in dotted form.
  EXPECT_THROW(l.load_yaml_text("inner:\n  ratio: 0.3\ninner:\n  count: 4\n", "dup.yaml"), ConfigError);
  EXPECT_THROW(l.load_yaml_text("inner:\n  ratio: 0.3\ninner.ratio: 0.4\n", "dup.yaml"), ConfigError);
  EXPECT_THROW(l.load_yaml_text("flag: true\nflag: false\n", "dup.yaml"), ConfigError);
  EXPECT_DOUBLE_EQ(d.inner.ratio, 0.5);
}

TEST(Params, SectionGivenAValueSaysAMappingIsExpected) {
  Demo d;
  ParamList l = describe(d);
  for (const auto& call : {std::function<void()>([&] { l.load_yaml_text("inner: 5\n", "s.yaml"); }),
                           std::function<void()>([&] { l.set_assignment("inner=5"); })}) {
    try {
      call();
      FAIL() << "a section given a value was accepted";
    } catch (const ConfigError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find("unknown key"), std::string::npos) << m;
      EXPECT_NE(m.find("'inner' is a section"), std::string::npos) << m;
      EXPECT_NE(m.find("expected a mapping"), std::string::npos) << m;
      EXPECT_NE(m.find("inner.ratio"), std::string::npos) << m;
    }
  }
  try {
    l.load_yaml_text("inner:\n  ratio:\n    x: 1\n", "s.yaml");
    FAIL() << "a value given a section was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'inner.ratio' is a value"), std::string::npos) << e.what();
  }
}

TEST(Params, YamlFileThatIsADirectoryIsAnError) {
  Demo d;
  ParamList l = describe(d);
  const std::string dir = ::testing::TempDir();
  try {
    l.load_yaml_file(dir);
    FAIL() << "a directory was accepted as a config file";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("directory"), std::string::npos) << e.what();
  }
}

TEST(Params, YamlKeysThatAreNotNamesAreConfigErrors) {
  Demo d;
  ParamList l = describe(d);
  EXPECT_THROW(l.load_yaml_text("? [a, b]\n: 1\n", "k.yaml"), ConfigError);
  EXPECT_THROW(l.load_yaml_text("inner: &a {ratio: 0.3}\nflag: *a\n", "k.yaml"), ConfigError);
}

}  // namespace
}  // namespace tidewatch
