// libFuzzer target: the PEER NGA strong-motion record reader (io::loadPeerRecord).
#include "fuzz_common.hpp"
#include "hexapose/io/peer_nga.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace hexapose;
  const std::string path = fuzz::writeInput(data, size, "input.AT2");
  fuzz::expectOnlyInputErrors(path, [&] { (void)io::loadPeerRecord(path); });
  return 0;
}
