// Unit tests of the layer's table code: units, FMI 2.0 rule checks, feedthrough resolution,
// GUID determinism and the generated XML, on small hand-built tables.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "freefloat/fmi/declarer.hpp"
#include "generator.hpp"
#include "table.hpp"
#include "units.hpp"

namespace {

using namespace ff::fmi;

struct S {
  double p = 1.0;
  double u[2] = {0, 0};
  double y = 0;
  int n = 0;
};

ModelDescription small() {
  ModelDescription md;
  md.modelName = "small";
  Declarer<S> d(md);
  d.real("p", &S::p).parameter().unit("rad").description("angle").start(0.25);
  d.displayUnit("p", "deg");
  d.real("u", &S::u).input().unit("N.m").description("torque");
  d.real("y", &S::y).output().unit("kg.m2/s").description("out");
  d.integer("n", &S::n).output().variability(Variability::Discrete).description("count");
  d.feedthrough("y", {"u"});
  return md;
}

TEST(Declarer, ChainedSettersSetTheNamedAttributes) {
  const ModelDescription md = small();
  ASSERT_EQ(md.variables.size(), 5u);  // p, u[1], u[2], y, n
  const Variable& p = md.find("p");
  EXPECT_EQ(p.causality, Causality::Parameter);
  EXPECT_EQ(p.variability, Variability::Fixed);
  EXPECT_EQ(p.unit, "rad");
  EXPECT_EQ(p.displayUnit, "deg");
  EXPECT_EQ(p.description, "angle");
  EXPECT_TRUE(p.hasStart);
  EXPECT_EQ(p.start, 0.25);
  const Variable& u2 = md.find("u[2]");
  EXPECT_EQ(u2.causality, Causality::Input);
  EXPECT_EQ(u2.variability, Variability::Continuous);
  EXPECT_EQ(u2.unit, "N.m");
  EXPECT_TRUE(u2.hasStart);  // an input has a start (0 until set)
  EXPECT_EQ(u2.offset, Declarer<S>::offsetOf(&S::u) + sizeof(double));
  const Variable& n = md.find("n");
  EXPECT_EQ(n.type, Type::Integer);
  EXPECT_EQ(n.causality, Causality::Output);
  EXPECT_EQ(n.variability, Variability::Discrete);
  EXPECT_FALSE(n.hasStart);  // a calculated output has none
  EXPECT_NE(modelDescriptionXml(md).find("unit=\"kg.m2/s\""), std::string::npos);
}

TEST(Declarer, PerElementUnitsAndStartsAtDeclaration) {
  ModelDescription md;
  Declarer<S> d(md);
  const unsigned vr = d.real("u", &S::u)
                          .parameter()
                          .units({"N", "N.m"})
                          .start(std::array<double, 2>{3.0, 4.0})
                          .valueReference();
  ASSERT_EQ(md.variables.size(), 2u);
  EXPECT_EQ(vr, 0u);
  EXPECT_EQ(md.variables[0].name, "u[1]");
  EXPECT_EQ(md.variables[0].unit, "N");
  EXPECT_EQ(md.variables[1].unit, "N.m");
  EXPECT_EQ(md.variables[1].start, 4.0);
  EXPECT_EQ(md.variables[1].offset, md.variables[0].offset + sizeof(double));
  EXPECT_TRUE(md.variables[1].hasStart);
  // An output of default initial is calculated: no start value (FMI 2.0 section 2.2.7) ...
  d.real("y", &S::y).output();
  EXPECT_FALSE(md.variables[2].hasStart);
  // ... unless declared exact.
  Declarer<S>(md).real("p", &S::p).output().initial(Initial::Exact);
  EXPECT_TRUE(md.variables[3].hasStart);
}

TEST(Declarer, AWrongNumberOfUnitsOrStartsNamesTheArray) {
  ModelDescription md;
  Declarer<S> d(md);
  try {
    d.real("u", &S::u).units({"m", "m", "m"});
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "u[1]: 3 units for 2 elements");
  }
  EXPECT_THROW(d.real("v", &S::u).start(std::array<double, 3>{}), std::logic_error);
}

TEST(Units, ParsesProductsQuotientsAndExponents) {
  // kg, m, s, A, K, mol, cd, rad
  EXPECT_EQ(parseUnit("N.m").e, (std::array<int, 8>{1, 2, -2, 0, 0, 0, 0, 0}));
  EXPECT_EQ(parseUnit("rad/s2").e, (std::array<int, 8>{0, 0, -2, 0, 0, 0, 0, 1}));
  EXPECT_EQ(parseUnit("kg.m2").e, (std::array<int, 8>{1, 2, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(parseUnit("1/s").e, (std::array<int, 8>{0, 0, -1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(parseUnit("m.s-1").e, parseUnit("m/s").e);
}

TEST(Units, RejectsUnknownSymbolsNamingThem) {
  try {
    parseUnit("furlong/s");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("furlong"), std::string::npos);
  }
  EXPECT_THROW(parseUnit("m//s"), std::invalid_argument);
  EXPECT_THROW(parseUnit("m/s/s"), std::invalid_argument);
  EXPECT_THROW(parseUnit(""), std::invalid_argument);
}

TEST(Table, ValidTableValidatesAndResolvesArrays) {
  const ModelDescription md = small();
  EXPECT_NO_THROW(validateDescription(md));
  EXPECT_EQ(resolveName(md, "u"), (std::vector<unsigned>{1, 2}));
  EXPECT_EQ(resolveName(md, "u[2]"), (std::vector<unsigned>{2}));
  EXPECT_TRUE(resolveName(md, "v").empty());
  const auto deps = outputDependencies(md);
  EXPECT_EQ(deps[3], (std::vector<unsigned>{1, 2}));
  EXPECT_TRUE(deps[4].empty());
}

void expectRejected(const ModelDescription& md, const std::string& fragment) {
  try {
    validateDescription(md);
    FAIL() << "accepted a table that should fail with '" << fragment << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Table, RejectsBreachesOfFmi2RulesNamingTheVariable) {
  ModelDescription md = small();
  md.variables[4].variability = Variability::Continuous;  // an Integer cannot be continuous
  expectRejected(md, "'n'");
  md = small();
  md.variables[1].variability = Variability::Fixed;  // fixed input does not exist
  expectRejected(md, "'u[1]'");
  md = small();
  md.variables[0].initial = Initial::Approx;  // a parameter is always exact
  expectRejected(md, "'p'");
  md = small();
  md.variables[0].start = std::nan("");
  expectRejected(md, "not finite");
  md = small();
  md.variables[0].unit = "parsec";
  expectRejected(md, "parsec");
  md = small();
  md.feedthrough.push_back({"y", {"nothing"}});
  expectRejected(md, "nothing");
  md = small();
  md.feedthrough.push_back({"u", {"u"}});  // an input is no output
  expectRejected(md, "not an output");
  md = small();
  md.variables[2].name = "u[1]";
  expectRejected(md, "twice");
  md = small();
  md.variables[3].offset = sizeof(S);
  expectRejected(md, "offset");
}

TEST(Guid, DeterministicAndSensitiveToEveryAttribute) {
  const std::string g = computeGuid(small());
  EXPECT_EQ(g, computeGuid(small()));
  EXPECT_EQ(g.size(), 38u);
  ModelDescription md = small();
  md.variables[0].start = 0.25000000000000006;  // next double: still a different table
  EXPECT_NE(computeGuid(md), g);
  md = small();
  md.variables[3].unit = "kg.m2/s2";
  EXPECT_NE(computeGuid(md), g);
  md = small();
  md.version = "0.1.1";
  EXPECT_NE(computeGuid(md), g);
}

TEST(Xml, CarriesUnitsDependenciesAndInitialUnknowns) {
  const std::string xml = modelDescriptionXml(small());
  EXPECT_NE(xml.find("guid=\"" + computeGuid(small()) + "\""), std::string::npos);
  EXPECT_NE(xml.find("<Unit name=\"N.m\">\n      <BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/>"),
            std::string::npos);
  EXPECT_NE(xml.find("<DisplayUnit name=\"deg\" factor=\"57.29577951308232\""), std::string::npos);
  // Outputs: y (index 4) depends on u[1], u[2] (indices 2, 3); n (5) on nothing.
  EXPECT_NE(xml.find("<Unknown index=\"4\" dependencies=\"2 3\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<Unknown index=\"5\" dependencies=\"\"/>"), std::string::npos);
  // Initial unknowns also depend on the exact parameter p (index 1).
  EXPECT_NE(xml.find("<Unknown index=\"4\" dependencies=\"1 2 3\"/>"), std::string::npos);
  EXPECT_NE(xml.find("<Real unit=\"rad\" displayUnit=\"deg\" start=\"0.25\"/>"), std::string::npos);
}

TEST(Xml, FormatRealRoundTripsShortest) {
  EXPECT_EQ(formatReal(0.1), "0.1");
  EXPECT_EQ(formatReal(1e-3), "0.001");
  const double third = 1.0 / 3.0;
  EXPECT_EQ(std::stod(formatReal(third)), third);
}

}  // namespace

namespace {

TEST(Html, CollapsesArraysAndSplitsWhereTheUnitChanges) {
  ModelDescription md = small();
  md.variables[2].unit = "N";  // u[2] now differs from u[1]
  const std::string html = documentationHtml(md);
  EXPECT_NE(html.find("<code>u[1]</code>"), std::string::npos);
  EXPECT_NE(html.find("<code>u[2]</code>"), std::string::npos);
  const std::string same = documentationHtml(small());
  EXPECT_NE(same.find("<code>u[1..2]</code></td><td>1..2</td>"), std::string::npos);
  EXPECT_NE(same.find("rad (shown in deg)"), std::string::npos);
  EXPECT_NE(same.find("<code>y</code> depends on <code>u</code>"), std::string::npos);
}

}  // namespace
