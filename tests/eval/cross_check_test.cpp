#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

// The C++ metrics must equal the independent Python implementation (tools/eval_reference.py) to 1e-9 on
// random GT/prediction pairs; tools/eval_compare.py generates them and compares every value.
TEST(EvalCrossCheck, CliMatchesIndependentPythonImplementation) {
  const std::filesystem::path script =
      std::filesystem::path(WORKZONE_SOURCE_DIR) / "tools" / "eval_compare.py";
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 not available";
  const std::string cmd = "python3 " + script.string() + " --cli " + WORKZONE_CLI_PATH +
                          " --trials 4 --videos 25 --seed 7 > /dev/null";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "run: " << cmd;
}
