// Shared harness of the Stabilis fuzz targets (tools/fuzz/README.md).
//
// Every reader must either succeed or throw stabilis::InputError naming the file it was given.
// Any other exception is a bug: it is printed and the process aborts, so libFuzzer records the
// input as a crash. Crashes, hangs (-timeout), ASan/UBSan reports and excessive memory
// (-rss_limit_mb / -malloc_limit_mb) are caught by libFuzzer and the sanitizers themselves.
// With STABILIS_FUZZ_VERBOSE=1 in the environment each InputError is printed (to replay inputs:
// `STABILIS_FUZZ_VERBOSE=1 build-fuzz/fuzz_spec FILE...`).
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include "stabilis/model/error.hpp"

namespace stabilis::fuzz {

template <class Read>
void ExpectSuccessOrInputError(const std::string& file, Read&& read) {
  try {
    read();
  } catch (const stabilis::InputError& e) {
    static const bool verbose = std::getenv("STABILIS_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "fuzz: InputError: %s\n", e.what());
    if (e.where().file != file) {
      std::fprintf(stderr, "fuzz: InputError names file '%s', expected '%s': %s\n",
                   e.where().file.c_str(), file.c_str(), e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an exception other than InputError escaped (%s): %s\n",
                 typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "fuzz: a non-std exception escaped\n");
    std::abort();
  }
}

}  // namespace stabilis::fuzz
