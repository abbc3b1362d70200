#!/usr/bin/env bash
# The numerics mode and the BLAS check (src/numerics/numerics.h):
#  - portable: runs of the quick suite under environments that ask the three dispatchers
#    for other kernels (OPENBLAS_CORETYPE, ONEDNN_MAX_CPU_ISA, ATEN_CPU_CAPABILITY) give
#    the same files as under a clean environment, and their manifests name the pins;
#  - every OpenBLAS variant installed (openmp, pthread, serial) gives the same files;
#  - the reference BLAS is refused at start (exit 2) with the command that fixes it;
#  - native runs, and records itself; an unknown mode is a usage error.
# Usage: numerics_test.sh FORAGE REPO_DIR
set -u
forage=$1
repo=$2
. "$repo/tests/support/testlib.sh"
cd "$repo"
same() {  # same A B: every run bit-identical, timing apart (forage verify)
  "$forage" verify "$1" "$2" --report "$work/verify" | grep -q " 0 agreed statistically, 0 differed"
}
runs=(--only "sharing-4x15,lr=0.001/seed-0" --only "marl,lr=0.001/seed-0" --only "centralised,lr=0.001/seed-0")
quick() {  # quick OUT [env assignments...]: three quick runs, one of each approach
  local out=$1
  shift
  env "$@" "$forage" run suites/quick.toml --out "$out" --jobs 2 "${runs[@]}" > "$out.log" 2>&1
}
key() {  # key MANIFEST NAME: a string value of the manifest
  sed -n "s/^  \"$2\": \"\\(.*\\)\",\$/\\1/p" "$1"
}

quick "$work/clean"
check "clean run" test $? -eq 0
manifest="$work/clean/marl,lr=0.001/seed-0/manifest.json"
check "manifest: numerics portable" test "$(key "$manifest" numerics)" = portable
check "manifest: OpenBLAS Haswell" test "$(key "$manifest" openblas_core)" = Haswell
check "manifest: oneDNN avx2" test "$(key "$manifest" onednn_isa)" = avx2
check "manifest: ATen AVX2" test "$(key "$manifest" aten_capability)" = AVX2
for k in torch_version blas blas_variant onednn_version cpu_model git_commit started_utc; do
  check "manifest: $k recorded" test -n "$(key "$manifest" $k)"
done
check "manifest: file checksums" grep -q '"files": {"train.csv": {"bytes": [0-9]*, "sha256": "[0-9a-f]\{64\}"}' "$manifest"

quick "$work/hostile" OPENBLAS_CORETYPE=Sandybridge ONEDNN_MAX_CPU_ISA=SSE41 DNNL_MAX_CPU_ISA=SSE41 \
  ATEN_CPU_CAPABILITY=default
check "hostile environment: run" test $? -eq 0
check "hostile environment: same files as a clean one" same "$work/clean" "$work/hostile"
hostile_manifest="$work/hostile/marl,lr=0.001/seed-0/manifest.json"
check "hostile environment: ATen still AVX2" test "$(key "$hostile_manifest" aten_capability)" = AVX2
check "hostile environment: OpenBLAS still Haswell" test "$(key "$hostile_manifest" openblas_core)" = Haswell
check "hostile environment: oneDNN still avx2" test "$(key "$hostile_manifest" onednn_isa)" = avx2
quick "$work/hostile2" OPENBLAS_CORETYPE=SkylakeX ONEDNN_MAX_CPU_ISA=AVX512_CORE ATEN_CPU_CAPABILITY=avx512
check "AVX-512 environment: same files as a clean one" same "$work/clean" "$work/hostile2"

# Every OpenBLAS build installed, loaded in place of libblas.so.3.
lib=/usr/lib/$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
variants=0
for variant in openmp pthread serial; do
  [ -e "$lib/openblas-$variant/libblas.so.3" ] || continue
  variants=$((variants + 1))
  quick "$work/$variant" LD_LIBRARY_PATH="$lib/openblas-$variant"
  check "$variant: run" test $? -eq 0
  check "$variant: loaded" test "$(key "$work/$variant/marl,lr=0.001/seed-0/manifest.json" blas_variant)" = "$variant"
  check "$variant OpenBLAS: same files as the default" same "$work/clean" "$work/$variant"
done
check "at least the OpenMP and pthread builds are installed (make deps)" test $variants -ge 2

# The reference BLAS: refused before anything runs, with the fix.
if [ -e "$lib/blas/libblas.so.3" ]; then
  LD_LIBRARY_PATH="$lib/blas" "$forage" run suites/quick.toml --out "$work/ref" "${runs[@]}" > "$work/ref.log" 2>&1
  rc=$?
  check "reference BLAS: exit 2" test $rc -eq 2
  check "reference BLAS: says so" grep -q "reference BLAS" "$work/ref.log"
  check "reference BLAS: names the fix" grep -q "update-alternatives --set libblas.so.3" "$work/ref.log"
  check "reference BLAS: nothing written" test ! -e "$work/ref"
fi

# native: the fastest kernels here, recorded; runs to the end.
"$forage" run suites/quick.toml --out "$work/native" --numerics native --only "marl,lr=0.001/seed-0" > "$work/native.log" 2>&1
check "native: run" test $? -eq 0
check "native: recorded" test "$(key "$work/native/marl,lr=0.001/seed-0/manifest.json" numerics)" = native
if grep -q avx512f /proc/cpuinfo; then
  check "native: OpenBLAS SkylakeX on AVX-512" test "$(key "$work/native/marl,lr=0.001/seed-0/manifest.json" openblas_core)" = SkylakeX
fi
"$forage" --version --numerics native > "$work/version" 2>&1
check "--version --numerics native" grep -q "^numerics native" "$work/version"
"$forage" run suites/quick.toml --out "$work/bad" --numerics fast > "$work/bad.log" 2>&1
check "unknown mode: exit 2" test $? -eq 2
check "unknown mode: names the option" grep -q -- "--numerics" "$work/bad.log"

finish
