// Words for /bin/sh: a record's command and the job lists must rerun as written.
#include <gtest/gtest.h>

#include "stablebc/common/shell_quote.h"

namespace stablebc {
namespace {

TEST(ShellQuote, PlainWordsStayAsTheyAre) {
  EXPECT_EQ(shell_quote("results/paper/quadrotor"), "results/paper/quadrotor");
  EXPECT_EQ(shell_quote("lr=1e-4,epochs:20@x%"), "lr=1e-4,epochs:20@x%");
}

TEST(ShellQuote, AnythingElseIsSingleQuoted) {
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("my results"), "'my results'");
  EXPECT_EQ(shell_quote("$HOME;rm"), "'$HOME;rm'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

}  // namespace
}  // namespace stablebc
