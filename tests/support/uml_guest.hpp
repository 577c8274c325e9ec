// Helpers for tests that run inside user-mode Linux (run_uml_tests.sh): the
// guest's work folder, whole-file reads of the logs the children write.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace marca::test {

// The folder run_uml_tests.sh gave the guest (MARCA_UML_WORK), else gtest's.
inline std::string uml_work_dir() {
  const char* w = std::getenv("MARCA_UML_WORK");
  return w != nullptr ? std::string(w) : ::testing::TempDir();
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace marca::test
