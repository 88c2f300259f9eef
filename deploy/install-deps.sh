#!/usr/bin/env bash
# Installs the Debian packages msc needs to build, test and run (suitesparse,
# openblas and liblapacke-dev's lapack.h: the Laplace-Beltrami eigenbases of
# per-vertex maps; protobuf-compiler, python3-protobuf, python3-numpy: the
# Python client, build/python;
# chromium: tests/test_view.sh opens `msc-client view` pages in it, headless;
# libpq-dev: mscd --database, a cluster's PostgreSQL store; postgresql: the
# server tests/test_mscd_cluster.sh starts for itself; clang and
# libclang-rt-14-dev: the libFuzzer harnesses of tests/fuzz).
# Idempotent: when everything is present it only checks and exits.
set -eu
pkgs="build-essential g++ make pkg-config libopenmesh-dev libprotobuf-c-dev
protobuf-c-compiler libsqlite3-dev libpq-dev postgresql libjansson-dev nettle-dev libcmocka-dev
python3 libsuitesparse-dev libopenblas-dev liblapacke-dev protobuf-compiler python3-protobuf python3-numpy
chromium clang libclang-rt-14-dev"
missing=""
for p in $pkgs; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "install-deps: installing:$missing" >&2
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
# shellcheck disable=SC2086
if ! $sudo apt-get install -y -q --no-install-recommends $missing >&2; then
    $sudo apt-get update -q >&2
    # shellcheck disable=SC2086
    $sudo apt-get install -y -q --no-install-recommends $missing >&2
fi
