// Fake digital lines: the level the test sets, failures when told.
#include <gtest/gtest.h>

#include "stereonav/hal/fake/fake_gpio.h"

namespace stereonav::hal {
namespace {

TEST(FakeDigitalInput, ReportsTheSetLevel) {
  FakeDigitalInput in;
  bool asserted = true;
  ASSERT_TRUE(in.read(&asserted));
  EXPECT_FALSE(asserted);
  in.set(true);
  ASSERT_TRUE(in.read(&asserted));
  EXPECT_TRUE(asserted);
  EXPECT_EQ(in.reads(), 2u);
}

TEST(FakeDigitalInput, UnreadableLineReturnsFalse) {
  FakeDigitalInput in(false);
  in.set_readable(false);
  bool asserted = false;
  EXPECT_FALSE(in.read(&asserted));
}

TEST(FakeDigitalOutput, RecordsWritesAndRefusesWhenUnwritable) {
  FakeDigitalOutput out;
  ASSERT_TRUE(out.write(true));
  EXPECT_TRUE(out.level());
  out.set_writable(false);
  EXPECT_FALSE(out.write(false));
  EXPECT_TRUE(out.level());
  EXPECT_EQ(out.writes(), 1u);
}

}  // namespace
}  // namespace stereonav::hal
