#include "core/schema.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/canonical.h"
#include "core/context.h"
#include "core/units.h"

namespace bblib {
namespace {

TEST(SchemaTest, ReferenceHexapodIsValid) {
  Schema schema = ReferenceHexapodSchema();
  EXPECT_TRUE(schema.Validate().ok()) << schema.Validate().ToString();
  EXPECT_EQ(schema.state.size(), 4u);
  EXPECT_EQ(schema.performance.size(), 10u);
  EXPECT_EQ(schema.parameters.size(), 11u);
}

TEST(SchemaTest, FindsFeaturesByNormalizedNameAndAlias) {
  Schema schema = ReferenceHexapodSchema();
  EXPECT_EQ(schema.FindPerformance("velocity x"), 0);
  EXPECT_EQ(schema.FindPerformance("Velocity_X"), 0);
  EXPECT_EQ(schema.FindPerformance("power consumption"), 8);
  EXPECT_EQ(schema.FindPerformance("power_consumption"), 8);
  EXPECT_EQ(schema.FindState("step hazard"), 0);
  EXPECT_EQ(schema.FindState("nonsense"), -1);
  EXPECT_EQ(schema.FindParameter("walking_speed.SpeedX"), 0);
}

TEST(SchemaTest, RejectsBadFeaturesNamingTheField) {
  Schema base = ReferenceHexapodSchema();
  {
    Schema s = base;
    s.state[1].min = 40;
    Status st = s.Validate();
    EXPECT_EQ(st.code(), StatusCode::kUnprocessable);
    EXPECT_EQ(st.details().at("field"), "/state_features/1");
    EXPECT_NE(st.message().find("less than max"), std::string::npos);
  }
  {
    Schema s = base;
    s.state[0].step = 0;
    EXPECT_EQ(s.Validate().details().at("field"), "/state_features/0/step");
  }
  {
    Schema s = base;
    s.state[0].step = NAN;
    EXPECT_EQ(s.Validate().details().at("field"), "/state_features/0/step");
  }
  {
    Schema s = base;
    s.performance[3].name = "velocity x";  // clashes with velocity_x after normalization
    Status st = s.Validate();
    EXPECT_EQ(st.details().at("field"), "/performance_features/3/name");
  }
  {
    Schema s = base;
    s.performance[5].optimum = Optimum::kNone;  // meta without optimum
    EXPECT_EQ(s.Validate().details().at("field"), "/performance_features/5/optimum");
  }
  {
    Schema s = base;
    s.performance[0].optimum = Optimum::kMax;  // action with optimum
    EXPECT_EQ(s.Validate().details().at("field"), "/performance_features/0/optimum");
  }
  {
    Schema s = base;
    s.parameters.push_back(s.parameters[0]);
    EXPECT_EQ(s.Validate().details().at("field"), "/parameters/11/name");
  }
  {
    Schema s = base;
    s.name = "bad name";
    EXPECT_EQ(s.Validate().details().at("field"), "/name");
  }
}

TEST(SchemaTest, DifferencesNameTheChangedFeature) {
  Schema a = ReferenceHexapodSchema();
  Schema b = a;
  b.state[2].step = 10;
  auto diff = a.Differences(b);
  ASSERT_EQ(diff.size(), 1u);
  EXPECT_NE(diff[0].find("slope_y"), std::string::npos);
  EXPECT_TRUE(a.Differences(a).empty());
}

TEST(DiscretizationTest, BinsAtEdgesAndRangeEnds) {
  Schema schema = ReferenceHexapodSchema();
  const StateFeature& hazard = schema.state[0];  // -0.30..0.30 step 0.02
  EXPECT_EQ(hazard.MaxBin(), 30);
  EXPECT_EQ(hazard.Bin(-0.30), 0);
  EXPECT_EQ(hazard.Bin(0.30), 30);
  EXPECT_EQ(hazard.Bin(-1.0), 0);   // clamped below
  EXPECT_EQ(hazard.Bin(5.0), 30);   // clamped above
  EXPECT_EQ(hazard.Bin(0.0), 15);
  EXPECT_EQ(hazard.Bin(0.04), 17);
  // floor((v - min)/step + 0.5): the upper half of a bin rounds up.
  EXPECT_EQ(hazard.Bin(-0.30 + 0.0099), 0);
  EXPECT_EQ(hazard.Bin(-0.30 + 0.0101), 1);
  const StateFeature& slope = schema.state[1];  // -40..40 step 5
  EXPECT_EQ(slope.MaxBin(), 16);
  EXPECT_EQ(slope.Bin(3.0), 9);   // 43/5 + 0.5 = 9.1
  EXPECT_EQ(slope.Bin(2.5), 9);   // exactly on the edge rounds up
  EXPECT_EQ(slope.Bin(2.4999), 8);
  EXPECT_DOUBLE_EQ(slope.BinCenter(9), 5.0);
  const StateFeature& roughness = schema.state[3];  // 0..1 step 0.1
  EXPECT_EQ(roughness.MaxBin(), 10);  // (1-0)/0.1 = 9.999999999999998 without the epsilon
  EXPECT_EQ(roughness.Bin(0.12), 1);
  EXPECT_EQ(roughness.Bin(1.0), 10);
  EXPECT_DOUBLE_EQ(roughness.BinCenter(10), 1.0);
  EXPECT_EQ(hazard.Bin(NAN), 0);
}

// Centers are the decimals they stand for: each bin's center prints with at most the decimals
// of min and step (-0.3 + 17 * 0.02 is 0.040000000000000036 in binary; the center is 0.04), and
// discretizes back to its bin. A step with no short decimal form keeps the binary formula.
TEST(DiscretizationTest, CentersAreTheirDecimals) {
  Schema schema = ReferenceHexapodSchema();
  const StateFeature& hazard = schema.state[0];  // -0.3..0.3 step 0.02
  EXPECT_EQ(hazard.BinCenter(17), 0.04);
  EXPECT_EQ(FormatNumber(hazard.BinCenter(17)), "0.04");
  EXPECT_NE(-0.3 + 17 * 0.02, 0.04);  // what the binary formula gives
  EXPECT_EQ(FormatNumber(hazard.BinCenter(19)), "0.08");
  for (const StateFeature& f : schema.state) {
    for (int bin = 0; bin <= f.MaxBin(); ++bin) {
      const std::string text = FormatNumber(f.BinCenter(bin));
      const auto point = text.find('.');
      const std::size_t decimals = point == std::string::npos ? 0 : text.size() - point - 1;
      EXPECT_LE(decimals, 2u) << f.name << " bin " << bin << ": " << text;
      EXPECT_EQ(f.Bin(f.BinCenter(bin)), bin) << f.name;
      EXPECT_NEAR(f.BinCenter(bin), f.min + bin * f.step, 1e-12) << f.name;
    }
  }
  StateFeature third{"x", "m", 0, 1, 1.0 / 3, 1, {}};
  EXPECT_EQ(third.BinCenter(2), 2 * (1.0 / 3));
  StateFeature wide{"y", "m", -1e6, 1e6, 0.125, 1, {}};
  EXPECT_EQ(wide.BinCenter(8000001), 0.125);
}

TEST(DiscretizationTest, UnevenRangeClampsTheLastCenter) {
  StateFeature f{"x", "m", 0, 1, 0.3, 1, {}};
  EXPECT_EQ(f.MaxBin(), 3);
  EXPECT_EQ(f.Bin(1.0), 3);
  EXPECT_DOUBLE_EQ(f.BinCenter(3), 0.9);
  EXPECT_DOUBLE_EQ(f.Normalize(2.0), 1.0);
  EXPECT_DOUBLE_EQ(f.Normalize(-2.0), 0.0);
}

TEST(DiscretizationTest, ContextMatchesSpecExample) {
  Schema schema = ReferenceHexapodSchema();
  Context c = Context::Discretize(schema, {0.04, 3.0, -1.0, 0.12});
  EXPECT_NEAR(c.Value(schema, 0), 0.04, 1e-12);
  EXPECT_DOUBLE_EQ(c.Value(schema, 1), 5.0);
  EXPECT_DOUBLE_EQ(c.Value(schema, 2), 0.0);
  EXPECT_NEAR(c.Value(schema, 3), 0.1, 1e-12);
  EXPECT_EQ(c.Key(schema), "roughness=1;slope_x=9;slope_y=8;step_hazard=17");
  Context partial = Context::Discretize(schema, {0.04, NAN, -1.0, 0.12});
  EXPECT_FALSE(partial.Has(1));
  EXPECT_EQ(partial.Key(schema), "roughness=1;slope_y=8;step_hazard=17");
}

TEST(UnitsTest, ConvertsExactlyWithinAQuantity) {
  EXPECT_DOUBLE_EQ(*UnitFactor("m", "mm"), 1000);
  EXPECT_DOUBLE_EQ(*UnitFactor("mm", "m"), 0.001);
  EXPECT_DOUBLE_EQ(*UnitFactor("\xc2\xb0/s", "deg/s"), 1);
  EXPECT_NEAR(*UnitFactor("rad", "deg"), 57.29577951308232, 1e-12);
  EXPECT_DOUBLE_EQ(*UnitFactor("kW", "W"), 1000);
  EXPECT_DOUBLE_EQ(*UnitFactor("Wh/m", "Wh/m"), 1);
  EXPECT_FALSE(UnitFactor("mm", "W").has_value());
  EXPECT_FALSE(UnitFactor("furlong", "m").has_value());
}

}  // namespace
}  // namespace bblib
