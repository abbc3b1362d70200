#include "numerics/numerics.h"

#include <dlfcn.h>
#include <link.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <vector>

namespace forage::numerics {
namespace {

Mode g_mode = Mode::kPortable;

Pins& MutablePins() {
  static Pins pins;
  return pins;
}

template <typename Fn>
Fn Symbol(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

bool CpuHasAvx512() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
}

// oneDNN 2.x's dnnl_cpu_isa_t values (dnnl_types.h) for the names we record.
constexpr int kDnnlIsaAll = 0x0;
constexpr int kDnnlIsaAvx2 = 0x7;
std::string DnnlIsaName(int isa) {
  switch (isa) {
    case 0x0: return "all";
    case 0x1: return "sse41";
    case 0x3: return "avx";
    case 0x7: return "avx2";
    case 0x407: return "avx2_vnni";
    case 0xf: return "avx512_mic";
    case 0x1f: return "avx512_mic_4ops";
    case 0x27: return "avx512_core";
    case 0x67: return "avx512_core_vnni";
    case 0xe7: return "avx512_core_bf16";
    case 0x3e7: return "avx512_core_amx";
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "isa-0x%x", isa);
  return buf;
}

void SetOrUnset(const char* name, const std::string& value) {
  if (value.empty()) {
    ::unsetenv(name);
  } else {
    ::setenv(name, value.c_str(), 1);
  }
}

// Every OpenBLAS mapped in this process. Debian's libblas.so.3 and libopenblas.so.0 are
// separate alternatives, so two builds (OpenMP and pthread) can be loaded at once.
std::vector<void*> LoadedOpenBlas() {
  std::vector<std::string> paths;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        const std::string name = info->dlpi_name ? info->dlpi_name : "";
        if (name.find("blas") != std::string::npos) {
          static_cast<std::vector<std::string>*>(data)->push_back(name);
        }
        return 0;
      },
      &paths);
  std::vector<void*> handles;
  for (const std::string& path : paths) {
    void* h = dlopen(path.c_str(), RTLD_NOLOAD | RTLD_LAZY);
    if (h && dlsym(h, "gotoblas_dynamic_init")) handles.push_back(h);
  }
  return handles;
}

// The file that defines `symbol` in the global scope (as LibTorch's calls resolve it).
std::string DefiningFile(const char* symbol) {
  void* address = dlsym(RTLD_DEFAULT, symbol);
  Dl_info info{};
  if (!address || !dladdr(address, &info) || !info.dli_fname) return "";
  std::error_code ec;
  const auto real = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::string(info.dli_fname) : real.string();
}

}  // namespace

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(' ', colon + 1));
    }
  }
  return "unknown";
}

std::string_view ModeName(Mode mode) { return mode == Mode::kNative ? "native" : "portable"; }

bool ParseMode(std::string_view name, Mode* mode) {
  if (name == "portable") *mode = Mode::kPortable;
  else if (name == "native") *mode = Mode::kNative;
  else return false;
  return true;
}

Mode CurrentMode() { return g_mode; }
const Pins& CurrentPins() { return MutablePins(); }

std::string SetUp(Mode mode) {
  g_mode = mode;
  Pins& pins = MutablePins();
  if (mode == Mode::kPortable) {
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
      return "--numerics portable needs a CPU with AVX2 and FMA, which this one lacks; "
             "use --numerics native (its results are bit-identical only on this kind of CPU)";
    }
    pins = {"Haswell", "AVX2", "avx2"};
  } else {
    // OpenBLAS 0.3.21 does not know every AVX-512 CPU (Zen 4 and 5 get Haswell kernels).
    pins = {CpuHasAvx512() ? "SkylakeX" : "", "", ""};
  }
  SetOrUnset("OPENBLAS_CORETYPE", pins.openblas_coretype);
  SetOrUnset("ONEDNN_MAX_CPU_ISA", pins.onednn_max_cpu_isa);
  SetOrUnset("DNNL_MAX_CPU_ISA", pins.onednn_max_cpu_isa);
  SetOrUnset("ATEN_CPU_CAPABILITY", pins.aten_cpu_capability);

  // OpenBLAS chose its kernel when it loaded: choose again, now that the variable is set,
  // in every copy loaded. The pthread build ignores OpenMP's thread count: one thread.
  using VoidFn = void (*)();
  for (void* h : LoadedOpenBlas()) {
    auto quit = reinterpret_cast<VoidFn>(dlsym(h, "gotoblas_dynamic_quit"));
    auto init = reinterpret_cast<VoidFn>(dlsym(h, "gotoblas_dynamic_init"));
    if (quit && init) {
      quit();
      init();
    }
    if (auto threads = reinterpret_cast<void (*)(int)>(dlsym(h, "openblas_set_num_threads"))) {
      threads(1);
    }
  }
  // oneDNN takes the variable at its first use too; the call makes sure.
  if (auto set_isa = Symbol<int (*)(int)>("dnnl_set_max_cpu_isa")) {
    set_isa(mode == Mode::kPortable ? kDnnlIsaAvx2 : kDnnlIsaAll);
  }

  const Facts f = LoadedFacts();
  if (!pins.openblas_coretype.empty() && !f.openblas_core.empty() &&
      f.openblas_core != pins.openblas_coretype) {
    return "OpenBLAS runs its " + f.openblas_core + " kernels, not the " +
           pins.openblas_coretype + " kernels --numerics " + std::string(ModeName(mode)) +
           " needs (is it a DYNAMIC_ARCH build?)";
  }
  if (mode == Mode::kPortable && !f.onednn_isa.empty() && f.onednn_isa != "avx2") {
    return "oneDNN uses " + f.onednn_isa + ", not the avx2 that --numerics portable needs";
  }
  return "";
}

void SetUpFromEnvironment() {
  Mode mode = Mode::kPortable;
  const char* name = std::getenv("FORAGE_NUMERICS");
  if (name && *name && !ParseMode(name, &mode)) {
    std::fprintf(stderr, "forage: FORAGE_NUMERICS=%s: expected portable or native\n", name);
    std::exit(2);
  }
  const std::string error = SetUp(mode);
  if (!error.empty()) {
    std::fprintf(stderr, "forage: %s\n", error.c_str());
    std::exit(2);
  }
}

Facts LoadedFacts() {
  Facts f;
  f.numerics = std::string(ModeName(g_mode));
  // Debian's libblas.so.3 of OpenBLAS is a thin layer over libopenblas.so.0 (two
  // alternatives, which apt can point at different builds): the latter computes.
  f.blas = DefiningFile("sgemm_");
  f.openblas = DefiningFile("openblas_get_corename");
  using StrFn = char* (*)();
  auto corename = Symbol<StrFn>("openblas_get_corename");
  auto config = Symbol<StrFn>("openblas_get_config");
  const bool blas_is_openblas = f.blas.find("openblas") != std::string::npos;
  if (corename && blas_is_openblas) {
    f.openblas_core = corename();
    if (config) f.openblas_config = config();
  }
  if (f.blas.empty()) f.blas_variant = "unknown";
  else if (!blas_is_openblas) f.blas_variant = f.blas.find("/blas/") != std::string::npos ? "reference" : "unknown";
  else if (f.openblas.find("openblas-openmp") != std::string::npos) f.blas_variant = "openmp";
  else if (f.openblas.find("openblas-pthread") != std::string::npos) f.blas_variant = "pthread";
  else if (f.openblas.find("openblas-serial") != std::string::npos) f.blas_variant = "serial";
  else f.blas_variant = "openblas";

  struct DnnlVersion {
    int major, minor, patch;
    const char* hash;
  };
  if (auto version = Symbol<const DnnlVersion* (*)()>("dnnl_version")) {
    const DnnlVersion* v = version();
    f.onednn_version =
        std::to_string(v->major) + "." + std::to_string(v->minor) + "." + std::to_string(v->patch);
  }
  if (auto isa = Symbol<int (*)()>("dnnl_get_effective_cpu_isa")) f.onednn_isa = DnnlIsaName(isa());
  f.cpu_model = CpuModel();
  return f;
}

std::string BlasProblem(const Facts& f) {
  static const char* kFix =
      "run `make deps`, or: update-alternatives --set libblas.so.3-x86_64-linux-gnu "
      "/usr/lib/x86_64-linux-gnu/openblas-openmp/libblas.so.3";
  if (f.blas_variant == "reference") {
    return "libblas.so.3 is the reference BLAS (" + f.blas +
           "), not OpenBLAS: its results differ from OpenBLAS's and it is about six times "
           "slower; " + kFix;
  }
  if (f.openblas_core.empty()) {
    return "libblas.so.3 is not an OpenBLAS forage can pin (" +
           (f.blas.empty() ? std::string("none loaded") : f.blas) + "); " + kFix;
  }
  return "";
}

std::string FactsText(const Facts& f) {
  std::string out;
  auto row = [&](const char* key, const std::string& value) {
    out += std::string(key) + " " + (value.empty() ? "-" : value) + "\n";
  };
  row("numerics", f.numerics);
  row("libtorch", f.torch_version);
  row("blas", f.blas);
  row("openblas", f.openblas);
  row("blas variant", f.blas_variant);
  row("openblas kernel", f.openblas_core);
  row("openblas config", f.openblas_config);
  row("onednn", f.onednn_version);
  row("onednn isa", f.onednn_isa);
  row("aten capability", f.aten_capability);
  row("threads", std::to_string(f.threads) + " per run");
  row("cpu", f.cpu_model);
  return out;
}

}  // namespace forage::numerics
