// resources/parameters.txt (parameter_file.hpp): a valid file's start values, and one error of
// one line for every way a file can be wrong: truncated anywhere, any single bit flipped, a
// huge count, unknown or non-parameter names, duplicates, non-finite values, another model's
// or another build's file.
#include <gtest/gtest.h>

#include <string>

#include "freefloat/fmi/declarer.hpp"
#include "parameter_file.hpp"
#include "table.hpp"

namespace {

using namespace ff::fmi;

struct S {
  double p = 1.0;
  double q[2] = {0, 0};
  double u = 0;
  double y = 0;
  int k = 0;
  int m = 0;
};

ModelDescription small() {
  ModelDescription md;
  md.modelName = "small";
  Declarer<S> d(md);
  d.real("p", &S::p).parameter().unit("rad").description("angle").start(0.25);
  d.real("q", &S::q).parameter().unit("m").description("lengths");
  d.real("u", &S::u).input().unit("N.m").description("torque");
  d.real("y", &S::y).output().unit("N.m").description("out");
  d.integer("k", &S::k).parameter().description("a parent").start(3);
  d.integer("m", &S::m).output().description("a count");
  return md;
}

/// The table of a robot model for an arm of `joints` joints (what declareRobotParameters
/// records; the variables do not matter to the file's checks).
ModelDescription jointed(int joints) {
  ModelDescription md = small();
  md.joints = joints;
  return md;
}

std::string file(const std::string& body, std::size_t count, const std::string& guid,
                 const std::string& joints = "") {
  const std::string text = "FreeFloat parameters 1\nmodel small\n" +
                           (joints.empty() ? "" : "joints " + joints + "\n") + "table " + guid +
                           "\ncount " + std::to_string(count) + "\n" + body;
  return text + "end " + fnv1aHex(text) + "\n";
}

std::string message(const std::string& text, const ModelDescription& md) {
  try {
    parseParameterFile(text, md, computeGuid(md));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ParameterFile, ValidFileGivesTheStartValues) {
  const ModelDescription md = small();
  const std::string text = file("p 0.5\nq[2] -1e-05\nu 7\n", 3, computeGuid(md));
  const ParameterFile f = parseParameterFile(text, md, computeGuid(md));
  ASSERT_EQ(f.overrides.size(), 3u);
  EXPECT_EQ(md.variables[f.overrides[2].first].name, "u");  // an input's start value
  EXPECT_EQ(md.variables[f.overrides[0].first].name, "p");
  EXPECT_EQ(f.overrides[0].second, 0.5);
  EXPECT_EQ(md.variables[f.overrides[1].first].name, "q[2]");
  EXPECT_EQ(f.overrides[1].second, -1e-05);
  EXPECT_NE(effectiveGuid(computeGuid(md), text), computeGuid(md));
  const ParameterFile withInteger = parseParameterFile(file("k -2\np 1\n", 2, computeGuid(md)), md,
                                                       computeGuid(md));  // an Integer parameter
  ASSERT_EQ(withInteger.overrides.size(), 2u);
  EXPECT_EQ(md.variables[withInteger.overrides[0].first].name, "k");
  EXPECT_EQ(withInteger.overrides[0].second, -2.0);
  EXPECT_EQ(effectiveGuid(computeGuid(md), text), effectiveGuid(computeGuid(md), text));
  EXPECT_NE(effectiveGuid(computeGuid(md), text),
            effectiveGuid(computeGuid(md), file("p 0.5\nq[2] -1e-06\n", 2, computeGuid(md))));
}

TEST(ParameterFile, EveryTruncationAndEveryBitFlipIsRefused) {
  const ModelDescription plain = small(), robot = jointed(6);
  for (const ModelDescription* table : {&plain, &robot}) {
    const ModelDescription& md = *table;
    const std::string text =
        file("p 0.5\nq[2] 3\n", 2, computeGuid(md), md.joints ? std::to_string(md.joints) : "");
    SCOPED_TRACE(text);
    EXPECT_EQ(message(text, md), "");
    for (std::size_t n = 0; n < text.size(); ++n) {
      const std::string m = message(text.substr(0, n), md);
      EXPECT_EQ(m.rfind("resources/parameters.txt: line ", 0), 0u) << n << ": " << m;
    }
    for (std::size_t i = 0; i < text.size(); ++i) {
      for (int bit = 0; bit < 8; ++bit) {
        std::string flipped = text;
        flipped[i] = static_cast<char>(flipped[i] ^ (1 << bit));
        const std::string m = message(flipped, md);
        EXPECT_EQ(m.rfind("resources/parameters.txt: line ", 0), 0u)
            << "byte " << i << " bit " << bit << ": " << m;
        EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      }
    }
  }
}

// The 'joints' line: it picks the table (parameterFileJoints reads it first), and the table it
// is checked against must be the one for that count.
TEST(ParameterFile, JointsLine) {
  const ModelDescription six = jointed(6), plain = small();
  const std::string g = computeGuid(six);
  EXPECT_EQ(parameterFileJoints(file("", 0, g)), 0);
  EXPECT_EQ(parameterFileJoints(file("", 0, g, "6")), 6);
  EXPECT_EQ(parseParameterFile(file("p 2\n", 1, g, "6"), six, g).overrides.size(), 1u);
  const struct {
    std::string text, expected;
  } cases[] = {
      {file("", 0, g, "1000000"), "line 3: joints '1000000' is not a joint count from 1 to 64"},
      {file("", 0, g, "0"), "line 3: joints '0' is not a joint count"},
      {file("", 0, g, "-6"), "line 3: joints '-6' is not a joint count"},
      {file("", 0, g, "+6"), "line 3: joints '+6' is not a joint count"},
      {file("", 0, g, "6x"), "line 3: joints '6x' is not a joint count"},
      {file("", 0, g, "7"), "line 3: joints 7, the table has 6"},
      {file("", 0, "{other}", "6"), "line 4: written for another build of 'small'"},
      {file("nope 1\n", 1, g, "6"), "line 6: model 'small' has no variable 'nope'"},
  };
  for (const auto& c : cases) {
    std::string m;
    try {
      parameterFileJoints(c.text);
      parseParameterFile(c.text, six, g);
    } catch (const Error& e) {
      m = e.what();
    }
    EXPECT_NE(m.find(c.expected), std::string::npos) << "got: " << m;
    EXPECT_EQ(m.rfind("resources/parameters.txt: ", 0), 0u) << m;
  }
  EXPECT_NE(message(file("", 0, computeGuid(plain), "6"), plain)
                .find("line 3: joints 6 for model 'small', which has no robot"),
            std::string::npos);
}

TEST(ParameterFile, EachWrongFileHasItsMessage) {
  const ModelDescription md = small();
  const std::string g = computeGuid(md);
  const struct {
    std::string text, expected;
  } cases[] = {
      {file("", 1000000000, g),
       "line 4: count 1000000000 exceeds the 5 Real and Integer parameters and Real inputs"},
      {"FreeFloat parameters 1\nmodel small\ntable " + g + "\ncount -1\n",
       "line 4: count '-1' is not a non-negative integer"},
      {file("nope 1\n", 1, g), "line 5: model 'small' has no variable 'nope'"},
      {file("y 1\n", 1, g), "line 5: 'y' is not a Real parameter or input, nor an Integer"},
      {file("m 1\n", 1, g), "line 5: 'm' is not a Real parameter or input, nor an Integer"},
      {file("k 1.0\n", 1, g), "line 5: value '1.0' of Integer 'k' is not an integer literal"},
      {file("k +1\n", 1, g), "line 5: value '+1' of Integer 'k' is not an integer literal"},
      {file("k 1e1\n", 1, g), "line 5: value '1e1' of Integer 'k' is not an integer literal"},
      {file("k 99999999999\n", 1, g), "line 5: value '99999999999' of Integer 'k' is not an"},
      {file("p 1\np 2\n", 2, g), "line 6: 'p' is given twice"},
      {file("p inf\n", 1, g), "line 5: value 'inf' of 'p' is not a finite number"},
      {file("p nan\n", 1, g), "line 5: value 'nan' of 'p' is not a finite number"},
      {file("p 1x\n", 1, g), "line 5: value '1x' of 'p' is not a finite number"},
      {file("p\n", 1, g), "line 5: expected 'name value'"},
      {file("", 0, "{other}"), "line 3: written for another build of 'small' (table {other}"},
      {"FreeFloat parameters 2\n", "line 1: not a FreeFloat parameter file"},
      {file("", 0, g) + "more\n", "line 6: text after the 'end' line"},
      {file("p 1\r\n", 1, g), "line 5: contains a carriage return or NUL byte"},
  };
  for (const auto& c : cases) {
    const std::string m = message(c.text, md);
    EXPECT_NE(m.find(c.expected), std::string::npos) << "got: " << m;
  }
  std::string other = file("", 0, g);
  other.replace(other.find("model small"), 11, "model large");
  EXPECT_NE(message(other, md).find("line 2: written for model 'large', this is 'small'"),
            std::string::npos);
}

TEST(ParameterFile, PathFromTheResourceLocation) {
  EXPECT_EQ(parameterFilePath("file:///tmp/a%20b/resources"), "/tmp/a b/resources/parameters.txt");
  EXPECT_EQ(parameterFilePath("file:/tmp/x/resources/"), "/tmp/x/resources/parameters.txt");
  EXPECT_EQ(parameterFilePath("file://localhost/r"), "/r/parameters.txt");
  EXPECT_EQ(parameterFilePath("http://host/r"), "");
  EXPECT_EQ(parameterFilePath(nullptr), "");
}

}  // namespace
