#!/usr/bin/env bash
# Installs the Debian packages named on the command line that are not installed yet.
# As root it runs apt-get; otherwise it prints the one command to run.
set -euo pipefail
missing=()
for p in "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

# libtorch-dev pulls in OpenBLAS, and apt may install the pthread build too, whose
# alternative (priority 100) beats the OpenMP build's (95). forage pins one BLAS thread
# either way, but the OpenMP build is the one torch's thread setting governs: select it.
select_openmp_blas() {
  local arch
  arch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
  local name want
  for name in libblas.so.3 liblapack.so.3 libopenblas.so.0; do
    want=/usr/lib/$arch/openblas-openmp/$name
    [ -e "$want" ] || continue
    if [ "$(update-alternatives --query "$name-$arch" 2>/dev/null | sed -n 's/^Value: //p')" != "$want" ]; then
      if [ "$(id -u)" -ne 0 ]; then
        # Not fatal: forage makes every OpenBLAS build single-threaded, with the same bits
        # (tests/run/numerics_test.sh); the OpenMP build is the tidy choice.
        echo "forage: note: $name is not the OpenMP OpenBLAS (the same bits, forage pins one thread); to select it: sudo update-alternatives --set $name-$arch $want" >&2
        continue
      fi
      echo "selecting $want for $name"
      update-alternatives --set "$name-$arch" "$want"
    fi
  done
}

if [ ${#missing[@]} -eq 0 ]; then
  select_openmp_blas
  exit 0
fi
cmd="apt-get install -y --no-install-recommends ${missing[*]}"
if [ "$(id -u)" -ne 0 ]; then
  echo "forage needs: ${missing[*]}" >&2
  echo "run: sudo apt-get update && sudo $cmd" >&2
  exit 1
fi
echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
select_openmp_blas
