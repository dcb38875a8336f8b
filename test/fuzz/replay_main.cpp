// Without libFuzzer (the regular gcc build), every fuzz target is linked with this main: it replays
// the checked-in corpus (and every crash found so far, which becomes a regression input) and then
// runs a fixed-seed random mutation smoke of the corpus. Registered in ctest.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  std::vector<std::vector<uint8_t>> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else {
      files.push_back(p);
    }
    for (const auto& f : files) {
      std::ifstream in(f, std::ios::binary);
      inputs.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  }
  for (const auto& in : inputs) LLVMFuzzerTestOneInput(in.data(), in.size());
  std::mt19937 rng(12345);
  inputs.push_back({});
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<uint8_t> buf = inputs[rng() % inputs.size()];
    const int edits = 1 + rng() % 8;
    for (int e = 0; e < edits; ++e) {
      switch (rng() % 4) {
        case 0: if (!buf.empty()) buf[rng() % buf.size()] = static_cast<uint8_t>(rng()); break;
        case 1: buf.insert(buf.begin() + (buf.empty() ? 0 : rng() % buf.size()), static_cast<uint8_t>(rng())); break;
        case 2: if (!buf.empty()) buf.erase(buf.begin() + rng() % buf.size()); break;
        case 3: if (!buf.empty()) buf.resize(rng() % buf.size()); break;
      }
    }
    LLVMFuzzerTestOneInput(buf.data(), buf.size());
  }
  std::printf("replayed %zu corpus inputs and 20000 mutations\n", inputs.size() - 1);
  return 0;
}
