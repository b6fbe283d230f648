// libFuzzer target: the scene parser on arbitrary text (run-fuzzer.sh builds and runs it). InputError is
// the parser's answer to bad input; anything else escaping it (another exception, a crash, a sanitizer
// report, a hang) is a finding.
//
// [[mesh]] tables make the parser read STL files. So that the fuzzer reads no arbitrary file, it works
// in a sandbox folder (SILODEM_FUZZ_SANDBOX, else a fresh empty one) and skips inputs whose mesh files
// are not plain names in it. An input may carry an STL file of its own: the bytes after a line
// "#STL" become the sandbox's fuzz.stl (and the text before it the scene), so the STL reader is
// fuzzed too.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <typeinfo>

#include "silodem/core/error.hpp"
#include "silodem/scene/parse.hpp"
#include "../../src/scene/toml.hpp"  // toml++ configured as the scene module uses it

namespace {

constexpr std::string_view kStlMarker = "\n#STL\n";
constexpr const char* kStlName = "fuzz.stl";

// A file name inside the sandbox folder: no separators, no "." or "..".
bool plainName(std::string_view name) {
  if (name.empty() || name.front() == '.') return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
          c == '.'))
      return false;
  return true;
}

// Whether every [[mesh]] file the parser could open is a plain name. Text that is not TOML never
// reaches the mesh tables; other shapes of "mesh" fail before any file is read.
bool meshFilesSafe(const std::string& text) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view("fuzz.toml"));
  } catch (const toml::parse_error&) {
    return true;
  }
  const toml::array* meshes = root["mesh"].as_array();
  if (!meshes) return true;
  for (const auto& m : *meshes) {
    const toml::table* t = m.as_table();
    if (!t) continue;
    if (const auto* file = t->get("file"); file && file->is_string() && !plainName(file->value_or(std::string())))
      return false;
  }
  return true;
}

[[noreturn]] void finding(const char* what, const char* type) {
  std::fprintf(stderr, "scene_fuzzer: FINDING: parseSceneText let %s escape: %s\n", type, what);
  std::fflush(stderr);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  std::filesystem::path sandbox;
  if (const char* dir = std::getenv("SILODEM_FUZZ_SANDBOX")) {
    sandbox = dir;
  } else {
    char pattern[] = "/tmp/silodem-fuzz-XXXXXX";
    if (!mkdtemp(pattern)) {
      std::perror("scene_fuzzer: mkdtemp");
      std::abort();
    }
    sandbox = pattern;
  }
  std::filesystem::current_path(sandbox);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t marker = text.find(kStlMarker);
  std::error_code ignored;
  if (marker != std::string::npos) {
    std::ofstream(kStlName, std::ios::binary | std::ios::trunc) << text.substr(marker + kStlMarker.size());
    text.resize(marker + 1);
  } else {
    std::filesystem::remove(kStlName, ignored);
  }
  if (!meshFilesSafe(text)) return -1;  // not kept in the corpus
  try {
    (void)silodem::scene::parseSceneText(text, "fuzz.toml");
  } catch (const silodem::InputError&) {
    // The parser's answer to bad input.
  } catch (const std::exception& e) {
    finding(e.what(), typeid(e).name());
  } catch (...) {
    finding("(not a std::exception)", "an unknown exception");
  }
  return 0;
}
