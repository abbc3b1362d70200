// The numerics mode: which CPU kernels compute the learning, and so which bits a run
// gives. Three dispatchers choose kernels by CPU: OpenBLAS (OPENBLAS_CORETYPE, read
// when the library loads, before main), oneDNN (ONEDNN_MAX_CPU_ISA: LibTorch's
// convolutions of batches above one) and ATen (ATEN_CPU_CAPABILITY). forage sets all
// three itself, before any library initialiser runs, whatever the environment says:
//
//   portable  every x86-64 CPU with AVX2 and FMA computes the same kernels (OpenBLAS
//             Haswell, oneDNN avx2, ATen avx2), so the same suite and seed give the same
//             bits on any such machine with the same packages. The default.
//   native    the fastest kernels this CPU has (OpenBLAS SkylakeX on AVX-512, whatever
//             oneDNN and ATen pick), bit-identical only on the same kind of CPU.
//
// Every executable that computes calls SetUp first: forage with its --numerics option,
// the test and bench mains with FORAGE_NUMERICS (default portable).
#pragma once

#include <string>
#include <string_view>

namespace forage::numerics {

enum class Mode { kPortable, kNative };

std::string_view ModeName(Mode mode);

// "portable" or "native" to a Mode; false for anything else.
bool ParseMode(std::string_view name, Mode* mode);

// The mode this process was set up in (portable before SetUp).
Mode CurrentMode();

// The values forage gave the three dispatchers' variables (empty: left to the library).
struct Pins {
  std::string openblas_coretype;
  std::string onednn_max_cpu_isa;
  std::string aten_cpu_capability;
};
const Pins& CurrentPins();

// Pins the three dispatchers for `mode` and makes BLAS single-threaded. Call before
// any computation, once per process. Returns an error message (the mode cannot be had
// on this CPU, or a dispatcher did not take its pin), empty on success.
std::string SetUp(Mode mode);

// The mode named by FORAGE_NUMERICS (portable when unset), for test and bench mains;
// SetUp on it, printing the error and exiting 2 on failure.
void SetUpFromEnvironment();

// What decides the bits, as loaded in this process. Torch-free: the ATen capability is
// filled in by the learning library (learn/team.h NumericsFacts()).
struct Facts {
  std::string numerics;          // portable | native
  std::string torch_version;
  std::string blas;              // the file serving sgemm_ (libblas.so.3 resolved)
  std::string openblas;          // the OpenBLAS that computes behind it (libopenblas.so.0)
  std::string blas_variant;      // openmp | pthread | serial | reference | unknown
  std::string openblas_core;     // OpenBLAS's kernel (openblas_get_corename), or ""
  std::string openblas_config;   // openblas_get_config
  std::string onednn_version;    // e.g. 2.6.3
  std::string onednn_isa;        // the ISA oneDNN will use (dnnl_get_effective_cpu_isa)
  std::string aten_capability;   // ATen's CPU capability (DEFAULT, AVX2, AVX512)
  std::string cpu_model;         // /proc/cpuinfo "model name": recorded, not bit-deciding
  int threads = 1;
};

// /proc/cpuinfo's "model name" ("unknown" without one): what time, never bits, depends on.
std::string CpuModel();

// The torch-free part of Facts (everything but torch_version and aten_capability).
Facts LoadedFacts();

// Non-empty when the loaded BLAS cannot give reproducible results (the reference BLAS,
// or an OpenBLAS that did not take the mode's kernel): the message names the one
// command that fixes it.
std::string BlasProblem(const Facts& facts);

// "key value" lines for `forage --version`.
std::string FactsText(const Facts& facts);

}  // namespace forage::numerics
