#pragma once
// toml++ as the scene module uses it; include toml++ only through this header. Header-only, with
// toml++'s TOML 1.1 features on: scenes rely on newlines inside inline tables (the particle list in
// INTERFACES.md), which the Debian shared library, built for TOML 1.0, rejects. Only the scene module
// parses TOML, so no other translation unit sees toml++ configured differently.
#undef TOML_HEADER_ONLY
#define TOML_HEADER_ONLY 1
#undef TOML_SHARED_LIB
#define TOML_SHARED_LIB 0
#undef TOML_ENABLE_UNRELEASED_FEATURES
#define TOML_ENABLE_UNRELEASED_FEATURES 1
#include <toml++/toml.h>
