#pragma once
// Bit-for-bit comparison of two ILC trial records (the parallel-trials tests of the trainer and of
// the evaluation): every recorded series equal, not close.
#include "bruce/ilc/trainer.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bruce::test {

inline void expectSameRecord(const ilc::TrialRecord& a, const ilc::TrialRecord& b, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_FALSE(a.failed) << a.failure;
  EXPECT_EQ(a.failed, b.failed);
  EXPECT_EQ(a.t, b.t);
  EXPECT_EQ(a.com_e, b.com_e);
  EXPECT_EQ(a.zmp_e_x, b.zmp_e_x);
  EXPECT_EQ(a.com_z, b.com_z);
  EXPECT_EQ(a.com_rate, b.com_rate);
  EXPECT_EQ(a.t_push, b.t_push);
  EXPECT_EQ(a.push_tick, b.push_tick);
  EXPECT_TRUE(a.e_raw == b.e_raw);
  EXPECT_TRUE(a.zmp_meas == b.zmp_meas);
  EXPECT_TRUE(a.zmp_des == b.zmp_des);
}

}  // namespace bruce::test
