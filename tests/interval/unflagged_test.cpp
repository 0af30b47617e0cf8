// This translation unit is built WITHOUT SHAPES_INTERVAL_FLAGS, as a host that
// forgot -frounding-math would be. The optimiser then folds the constant
// [1,1]/[3,3] in round-to-nearest (lo == hi), and interval_self_test() must
// say so. It is its own executable: the inline interval functions compiled
// with other flags must not be merged with the sound ones.
#include <gtest/gtest.h>
#include <shapes/interval.hpp>

namespace {

TEST(IntervalSelfTest, CatchesBuildWithoutRoundingMath) {
#ifdef __OPTIMIZE__
    EXPECT_FALSE(shapes::interval_self_test());
#else
    GTEST_SKIP() << "unoptimised build: nothing is folded, so nothing to catch";
#endif
}

} // namespace
