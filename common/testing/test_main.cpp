// gtest main for every project test: gives the test (and the programs it starts) the environment a
// user's shell gets from `tools/tp`, so a test binary works from ctest or run by hand.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace {
void Prepend(const char* var, const std::string& value) {
  const char* old = std::getenv(var);
  const std::string v = old && *old ? value + ":" + old : value;
  setenv(var, v.c_str(), 1);
}
}  // namespace

int main(int argc, char** argv) {
  Prepend("PATH", std::string(TP_BINARY_DIR "/bin:") + TP_VENV_DIR "/bin");
  Prepend("PYTHONPATH", TP_BINARY_DIR "/lcmtypes/python");
  Prepend("CLASSPATH", TP_BINARY_DIR "/lcmtypes/tp_lcmtypes.jar");
  setenv("TP_ROOT", TP_SOURCE_DIR, 0);
  setenv("TP_BUILD", TP_BINARY_DIR, 0);
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
