#include "engine/environment/current_profile.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <vector>

#include "engine/environment/ocean.h"

namespace fps::engine {
namespace {

// Row values pass through one cos/sin of the direction and, between rows, one interpolation: a few
// ulp of the speed.
constexpr double kRoundoffTol = 8 * std::numeric_limits<double>::epsilon();

std::vector<CurrentRow> Table() {
  return {CurrentRow{0.0, 1.0, 0.0}, CurrentRow{50.0, 0.5, 90.0}, CurrentRow{100.0, 0.2, 90.0}};
}

void ExpectVec(const Vec3& got, double x, double y, const char* where) {
  EXPECT_NEAR(got.x(), x, kRoundoffTol) << where;
  EXPECT_NEAR(got.y(), y, kRoundoffTol) << where;
  EXPECT_EQ(got.z(), 0.0) << where;  // horizontal current
}

TEST(CurrentProfile, EmptyIsNoCurrent) {
  const CurrentProfile c;
  EXPECT_TRUE(c.empty());
  EXPECT_EQ(c.Velocity(-10.0), Vec3::Zero());
  EXPECT_EQ(c.Velocity(1.0), Vec3::Zero());
}

TEST(CurrentProfile, ValuesAtRows) {
  const CurrentProfile c(Table());
  ExpectVec(c.Velocity(0.0), 1.0, 0.0, "surface row");
  ExpectVec(c.Velocity(-50.0), 0.0, 0.5, "middle row, flowing towards +y");
  ExpectVec(c.Velocity(-100.0), 0.0, 0.2, "last row");
}

TEST(CurrentProfile, InterpolatesVelocityComponentsInDepth) {
  const CurrentProfile c(Table());
  // Half-way between (1, 0) and (0, 0.5): the chord, speed 0.559, not the mean speed 0.75.
  ExpectVec(c.Velocity(-25.0), 0.5, 0.25, "between rows 0 and 1");
  ExpectVec(c.Velocity(-90.0), 0.0, 0.5 + 0.8 * (0.2 - 0.5), "between rows 1 and 2");
}

TEST(CurrentProfile, DirectionIsWhereTheWaterGoes) {
  const CurrentProfile c(std::vector<CurrentRow>{CurrentRow{0.0, 2.0, 180.0}});
  ExpectVec(c.Velocity(-5.0), -2.0, 0.0, "towards -x");
  const CurrentProfile d(std::vector<CurrentRow>{CurrentRow{0.0, 1.0, 45.0}});
  ExpectVec(d.Velocity(-5.0), std::sqrt(0.5), std::sqrt(0.5), "towards +x+y");
}

TEST(CurrentProfile, ConstantBeyondTableEnds) {
  const std::vector<CurrentRow> rows = {CurrentRow{10.0, 1.0, 0.0}, CurrentRow{20.0, 3.0, 0.0}};
  const CurrentProfile c(rows);
  ExpectVec(c.Velocity(-5.0), 1.0, 0.0, "above the first row");
  ExpectVec(c.Velocity(-500.0), 3.0, 0.0, "below the table");
  ExpectVec(c.Velocity(-15.0), 2.0, 0.0, "between");
}

TEST(CurrentProfile, SurfaceValueInsideCrest) {
  const CurrentProfile c(Table());
  ExpectVec(c.Velocity(1.5), 1.0, 0.0, "z > 0 takes the surface value");
}

TEST(CurrentProfile, RejectsUnorderedRows) {
  const std::vector<CurrentRow> rows = {CurrentRow{20.0, 1.0, 0.0}, CurrentRow{10.0, 1.0, 0.0}};
  EXPECT_THROW(CurrentProfile{rows}, std::logic_error);
  const std::vector<CurrentRow> negative = {CurrentRow{-1.0, 1.0, 0.0}};
  EXPECT_THROW(CurrentProfile{negative}, std::logic_error);
}

TEST(Ocean, CurrentOnlyAndCurrentUpToSurface) {
  EnvironmentSpec env;
  env.depth_m = 100.0;
  env.current = Table();
  const Ocean calm(env);
  const std::vector<Vec3> p = {{0, 0, -25.0}, {0, 0, -300.0}, {0, 0, 0.0}, {0, 0, 0.1}};
  std::vector<Vec3> u(p.size()), a(p.size());
  calm.Kinematics(p, 0.0, FieldScale{1.0, 0.5}, u, a);
  ExpectVec(u[0], 0.25, 0.125, "scaled current");
  ExpectVec(u[1], 0.0, 0.1, "below the table, scaled");
  ExpectVec(u[2], 0.5, 0.0, "at the mean surface");
  EXPECT_EQ(u[3], Vec3::Zero());  // above still water: dry
  for (const Vec3& ai : a) EXPECT_EQ(ai, Vec3::Zero());

  // Under a crest, with the depth below the mean level, the surface current continues up to the
  // instantaneous surface; with the depth below the instantaneous surface (the default) the point
  // 0.5 m under the crest reads the table at d = 0.5: 1.0 → (0, 0.5) over 50 m, 1 % of the way.
  WaveComponentSpec wave;
  wave.height_m = 4.0;
  wave.period_s = 10.0;
  env.waves = {wave};
  env.stretching = Stretching::kVertical;
  const std::vector<Vec3> q = {{0, 0, 1.5}};  // t = 0, x = 0: crest, η = 2
  for (CurrentReference ref : {CurrentReference::kMeanLevel, CurrentReference::kInstantaneousSurface}) {
    env.current_reference = ref;
    const Ocean ocean(env);
    std::vector<Vec3> uq(1), aq(1), uw(1), aw(1);
    ocean.Kinematics(q, 0.0, FieldScale{}, uq, aq);
    ocean.waves().Kinematics(q, 0.0, 1.0, uw, aw);
    if (ref == CurrentReference::kMeanLevel)
      ExpectVec(uq[0] - uw[0], 1.0, 0.0, "surface current in the crest");
    else
      ExpectVec(uq[0] - uw[0], 0.99, 0.005, "0.5 m below the crest");
  }
}

}  // namespace
}  // namespace fps::engine
