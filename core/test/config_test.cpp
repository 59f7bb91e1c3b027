#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include <recede/config.hpp>
#include <recede/params.hpp>

namespace recede {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  const fs::path d =
      fs::temp_directory_path() / ("recede_config_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(Config, PositionsAndPaths) {
  const ConfigNode n = parse_yaml("a:\n  b: 1.5\n  c: [1, 2, 3]\n", "mem.yaml");
  const ConfigNode& b = n.at("a").at("b");
  EXPECT_EQ(b.mark().line, 2);
  EXPECT_EQ(b.mark().column, 6);
  EXPECT_EQ(b.path(), "a.b");
  EXPECT_DOUBLE_EQ(b.as_double(), 1.5);
  EXPECT_EQ(n.at("a").at("c").elements()[2].path(), "a.c[2]");
  EXPECT_EQ(n.at("a").at("c").as_double_vector(), (std::vector<double>{1, 2, 3}));
}

TEST(Config, TypeErrorsNameFileLineAndKey) {
  const ConfigNode n = parse_yaml("x:\n  y: hello\n  z: .nan\n  s: \"3\"\n", "f.yaml");
  const std::string e1 = error_of([&] { (void)n.at("x").at("y").as_double(); });
  EXPECT_NE(e1.find("f.yaml:2:6"), std::string::npos) << e1;
  EXPECT_NE(e1.find("key 'x.y'"), std::string::npos) << e1;
  EXPECT_NE(e1.find("expected a finite number"), std::string::npos) << e1;
  const std::string e2 = error_of([&] { (void)n.at("x").at("z").as_double(); });
  EXPECT_NE(e2.find("finite"), std::string::npos) << e2;
  const std::string e3 = error_of([&] { (void)n.at("x").at("s").as_double(); });
  EXPECT_NE(e3.find("string"), std::string::npos) << e3;
  const std::string e4 = error_of([&] { (void)n.at("x").at("missing"); });
  EXPECT_NE(e4.find("missing required key 'missing'"), std::string::npos) << e4;
}

TEST(Config, MalformedYamlHasAPosition) {
  const std::string e = error_of([] { (void)parse_yaml("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_NE(e.find("bad.yaml:"), std::string::npos) << e;
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
  const std::string d = error_of([] { (void)parse_yaml("a: 1\na: 2\n", "dup.yaml"); });
  EXPECT_NE(d.find("duplicate key 'a'"), std::string::npos) << d;
}

TEST(Config, MissingFile) {
  const std::string e = error_of([] { (void)load_yaml_file("/nonexistent/x.yaml"); });
  EXPECT_NE(e.find("/nonexistent/x.yaml"), std::string::npos) << e;
}

TEST(Config, UnknownKeySuggestsClosest) {
  const ConfigNode n = parse_yaml("planner: {}\ncontroler: {}\n", "k.yaml");
  const std::string e = error_of([&] {
    n.require_keys_in({"planner", "controller"}, "the config");
  });
  EXPECT_NE(e.find("k.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'controller'"), std::string::npos) << e;
}

TEST(Config, ExtendsOverridesAndRelativePaths) {
  const fs::path d = temp_dir();
  fs::create_directories(d / "base");
  write(d / "base" / "base.yaml",
        "robot:\n  urdf: robot.urdf\nplanner:\n  plugin: direct\n  params: {a: 1, b: 2}\n");
  write(d / "top.yaml", "extends: base/base.yaml\nplanner:\n  params: {b: 3}\n");
  const ConfigNode c = load_config(d / "top.yaml", {"planner.params.a=7", "new.key=[1, 2]"});
  EXPECT_EQ(c.at("planner").at("plugin").scalar(), "direct");
  EXPECT_EQ(c.at("planner").at("params").at("a").as_int(), 7);
  EXPECT_EQ(c.at("planner").at("params").at("b").as_int(), 3);
  EXPECT_EQ(c.at("new").at("key").as_double_vector().size(), 2u);
  // The relative path resolves against the folder of the file that wrote it (base/).
  EXPECT_EQ(c.at("robot").at("urdf").as_path(), (d / "base" / "robot.urdf").lexically_normal());
  EXPECT_EQ(c.at("planner").at("params").at("b").path(), "planner.params.b");
  write(d / "loop.yaml", "extends: loop.yaml\n");
  EXPECT_NE(error_of([&] { (void)load_config(d / "loop.yaml"); }).find("circular"),
            std::string::npos);
  EXPECT_NE(error_of([&] { (void)load_config(d / "top.yaml", {"novalue"}); }).find("KEY=VALUE"),
            std::string::npos);
  fs::remove_all(d);
}

TEST(Config, YamlRoundTrip) {
  const ConfigNode n = parse_yaml("a: {b: [1, 2], c: \"x: y\"}\nl:\n  - {k: 1}\n  - 2\n", "r.yaml");
  const ConfigNode back = parse_yaml(n.to_yaml(), "again.yaml");
  EXPECT_EQ(back.at("a").at("c").scalar(), "x: y");
  EXPECT_EQ(back.at("a").at("b").as_double_vector(), (std::vector<double>{1, 2}));
  EXPECT_EQ(back.at("l").elements()[0].at("k").as_int(), 1);
}

TEST(Config, ControlCharactersRoundTripQuoted) {
  const std::string text = std::string("a: [1, \"x\\0y\\t\"]\nb: \"\\x01z\"\n");
  const ConfigNode n = parse_yaml(text, "r.yaml");
  ASSERT_EQ(n.at("a").elements()[1].scalar(), std::string("x\0y\t", 4));
  const std::string emitted = n.to_yaml();
  const ConfigNode back = parse_yaml(emitted, "again.yaml");
  EXPECT_EQ(back.at("a").elements()[1].scalar(), std::string("x\0y\t", 4)) << emitted;
  EXPECT_EQ(back.at("b").scalar(), "\x01z") << emitted;
  EXPECT_EQ(back.to_yaml(), emitted);
}

ParamSchema test_schema() {
  ParamSchema s;
  s.real("max_time_s", 1.0, "s", 0.001, 60.0, "time budget");
  s.integer("iterations", 10, 1, 1000, "iterations");
  s.boolean("fast", false, "go fast");
  s.choice("mode", "a", {"a", "b"}, "mode");
  s.reals("weights", "[1, 2, 3]", "", 0.0, 10.0, "weights", 3);
  s.path("file", "", "a file", true);
  return s;
}

TEST(Params, DefaultsAndValues) {
  const ConfigNode n = parse_yaml("file: x.yaml\nfast: true\n", "/tmp/p.yaml");
  const Params p = validate_params(test_schema(), n, "demo");
  EXPECT_DOUBLE_EQ(p.get_real("max_time_s"), 1.0);
  EXPECT_EQ(p.get_int("iterations"), 10);
  EXPECT_TRUE(p.get_bool("fast"));
  EXPECT_EQ(p.get_string("mode"), "a");
  EXPECT_EQ(p.get_reals("weights").size(), 3u);
  EXPECT_EQ(p.get_path("file"), fs::path("/tmp/x.yaml"));
  EXPECT_TRUE(p.was_set("fast"));
  EXPECT_FALSE(p.was_set("mode"));
}

TEST(Params, EveryErrorNamesPluginParameterAndPosition) {
  auto err = [](const std::string& yaml) {
    return error_of(
        [&] { (void)validate_params(test_schema(), parse_yaml(yaml, "p.yaml"), "demo"); });
  };
  const std::string unknown = err("file: f\nmax_tme_s: 2\n");
  EXPECT_NE(unknown.find("p.yaml:2:1"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("did you mean 'max_time_s'"), std::string::npos) << unknown;
  const std::string type = err("file: f\niterations: many\n");
  EXPECT_NE(type.find("p.yaml:2:13"), std::string::npos) << type;
  EXPECT_NE(type.find("parameter 'iterations'"), std::string::npos) << type;
  const std::string range = err("file: f\nmax_time_s: 100\n");
  EXPECT_NE(range.find("out of range [0.001, 60] s"), std::string::npos) << range;
  const std::string missing = err("fast: true\n");
  EXPECT_NE(missing.find("requires parameter 'file'"), std::string::npos) << missing;
  const std::string choice = err("file: f\nmode: c\n");
  EXPECT_NE(choice.find("not one of: a, b"), std::string::npos) << choice;
  const std::string length = err("file: f\nweights: [1, 2]\n");
  EXPECT_NE(length.find("expected 3 numbers"), std::string::npos) << length;
  const std::string nan = err("file: f\nmax_time_s: .nan\n");
  EXPECT_NE(nan.find("finite"), std::string::npos) << nan;
}

// A removed parameter is refused by name with its message, at its position; it is not listed.
TEST(Params, RemovedParameterIsRefusedWithItsMessage) {
  ParamSchema s = test_schema();
  s.removed("stride", "it had no effect (use iterations)");
  EXPECT_EQ(s.find("stride"), nullptr);
  const std::string e = error_of(
      [&] { (void)validate_params(s, parse_yaml("file: f\nstride: 5\n", "p.yaml"), "demo"); });
  EXPECT_NE(e.find("p.yaml:2:9: key 'stride'"), std::string::npos) << e;
  EXPECT_NE(e.find("plugin 'demo' no longer has parameter 'stride': it was removed; it had no "
                   "effect (use iterations)"),
            std::string::npos)
      << e;
  EXPECT_THROW(s.removed("iterations", "x"), std::logic_error);
  EXPECT_THROW(s.integer("stride", 1, 0, 10, "again"), std::logic_error);
}

}  // namespace
}  // namespace recede

namespace recede {
namespace {

// Bytes that are not UTF-8 (here a UTF-16 byte-order mark inside a key) are refused with their
// position, so an emitted config always reads back as the same text.
TEST(Config, TextThatIsNotUtf8IsRefusedWithItsPosition) {
  try {
    (void)parse_yaml("a: 1\n  \xfe\xff\xff\xfbsrdf: x\n", "bytes.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes.yaml:2:3: the file is not UTF-8 text"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(parse_yaml("\xEF\xBB\xBFname: \"caf\xC3\xA9\"\n", "bom.yaml").at("name").scalar(),
            "caf\xC3\xA9");
  // NUL bytes would make yaml-cpp read the text as UTF-32.
  EXPECT_THROW((void)parse_yaml(std::string("a\0\0\0\0,\x0c\0000.5]\n", 13), "nul.yaml"),
               ConfigError);
}

}  // namespace
}  // namespace recede
