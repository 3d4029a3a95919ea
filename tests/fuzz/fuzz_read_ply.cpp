// libFuzzer target: qc::read_raw_mesh on arbitrary .ply bytes, then repair (build_polymesh).
// Every input must either load or raise qc::InputError; anything else (crash, sanitizer report,
// other exception) is a bug. Built with -DQC_FUZZ=ON and clang (see tests/fuzz/CMakeLists.txt).
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return qc::fuzz::read_and_repair(data, size, ".ply");
}
