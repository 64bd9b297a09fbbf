// libFuzzer target on the model loader: any byte string is either a model or a ModelError,
// never a crash, a hang, a sanitizer report or another exception.
#include <cstddef>
#include <cstdint>
#include <string>

#include "model/ModelLoader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(data, data + size);
  } catch (const nlohmann::json::exception&) {
    return 0;  // not JSON: parseJsonFile turns this into a ModelError (tested elsewhere)
  }
  try {
    const auto m = hemoloop::model::loadModel(doc, "fuzz.json");
    (void)m;
  } catch (const hemoloop::model::ModelError&) {
  }
  return 0;
}
