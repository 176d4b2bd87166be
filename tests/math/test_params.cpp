// Declared parameter fields (math/params.hpp): the checks, messages and part schema that come
// from one table, on a struct made for the test.
#include <gtest/gtest.h>

#include <limits>
#include <optional>
#include <string>

#include "awquad/math/error.hpp"
#include "awquad/math/params.hpp"

namespace awquad {
namespace {

enum class Mode { Fast, Careful };

struct Toy {
  double mass_kg = 1.0;
  int order = 4;
  Vec3 axes_m{1.0, 2.0, 3.0};
  std::optional<double> radius_m;
  bool on = true;
  Mode mode = Mode::Fast;

  static constexpr auto fields() {
    return std::tuple{
        field("mass", &Toy::mass_kg, "kg", Range::closed(1e-3, 1e4), "mass"),
        field("order", &Toy::order, "1", Range::closed(1.0, 8.0), "order"),
        field("axes", &Toy::axes_m, "m", Range::half_open(0.0, 10.0), "semi-axes"),
        field("radius", &Toy::radius_m, "m", Range::at_least(0.0), "radius, when set"),
        field("on", &Toy::on, "switch"),
        choice("mode", &Toy::mode, "how", {{"fast", Mode::Fast}, {"careful", Mode::Careful}}),
    };
  }
};

std::string message_of(const Toy& t) {
  try {
    validate_fields(t, "toy");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Params, RangeTextAndMembership) {
  EXPECT_EQ(Range::closed(1e-3, 1e4).text(), "in [0.001, 10000]");
  EXPECT_EQ(Range::half_open(0, 1).text(), "in (0, 1]");
  EXPECT_EQ(Range::open(0, 180).text(), "in (0, 180)");
  EXPECT_EQ(Range::at_least(0).text(), ">= 0");
  EXPECT_EQ(Range::positive().text(), "> 0");
  EXPECT_EQ(Range::finite().text(), "finite");
  EXPECT_TRUE(Range::closed(0, 1).contains(0.0));
  EXPECT_FALSE(Range::half_open(0, 1).contains(0.0));
  EXPECT_TRUE(Range::half_open(0, 1).contains(1.0));
  EXPECT_FALSE(Range::open(0, 1).contains(1.0));
  EXPECT_FALSE(Range::finite().contains(std::numeric_limits<double>::quiet_NaN()));
}

TEST(Params, ValidateFieldsNamesFieldValueAndRange) {
  EXPECT_EQ(message_of(Toy{}), "");
  Toy t;
  t.mass_kg = -1.0;
  EXPECT_EQ(message_of(t), "toy.mass = -1: expected a value in [0.001, 10000]");
  t = Toy{};
  t.order = 9;
  EXPECT_EQ(message_of(t), "toy.order = 9: expected a value in [1, 8]");
  t = Toy{};
  t.axes_m[1] = 0.0;
  EXPECT_EQ(message_of(t), "toy.axes[1] = 0: expected a value in (0, 10]");
  t = Toy{};
  t.axes_m[2] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message_of(t), "toy.axes[2] = inf: expected a finite number");
  t = Toy{};
  t.radius_m = -0.5;
  EXPECT_EQ(message_of(t), "toy.radius = -0.5: expected a value >= 0");
  t = Toy{};
  t.mode = static_cast<Mode>(7);
  EXPECT_EQ(message_of(t), "toy.mode: expected one of \"fast\", \"careful\"");
}

struct ToyPart {
  double gain = 2.0;
  double limit = 5.0;
  static constexpr auto fields() {
    return std::tuple{field("gain", &ToyPart::gain, "1/s", Range::closed(0.0, 50.0), "gain"),
                      field("limit", &ToyPart::limit, "m/s", Range::closed(0.1, 10.0), "limit")};
  }
};

TEST(Params, PartSchemaAndValuesComeFromTheDeclaration) {
  const PartSchema schema = part_schema<ToyPart>();
  ASSERT_EQ(schema.size(), 2u);
  EXPECT_EQ(schema[0].name, "gain");
  EXPECT_EQ(schema[0].default_value, 2.0);
  EXPECT_EQ(schema[0].min, 0.0);
  EXPECT_EQ(schema[0].max, 50.0);
  EXPECT_EQ(schema[1].unit, "m/s");
  const PartParams p = PartParams::resolve(schema, {{"limit", 7.5}}, "controller.params", "toy");
  const ToyPart t = from_part_params<ToyPart>(p);
  EXPECT_EQ(t.gain, 2.0);
  EXPECT_EQ(t.limit, 7.5);
  EXPECT_THROW(PartParams::resolve(schema, {{"limit", 11.0}}, "controller.params", "toy"),
               InputError);
}

}  // namespace
}  // namespace awquad
