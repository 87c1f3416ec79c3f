#include <gtest/gtest.h>
#include "kernels/delta.hpp"
TEST(Delta, Placeholder) { EXPECT_NEAR(ff::ref::phi_cosine(0.0), 0.5, 1e-15); }
