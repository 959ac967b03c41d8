#!/usr/bin/env bash
# bench/lammps/install.sh -- install LAMMPS (Debian package 'lammps', binary 'lmp', built with
# Open MPI; the package pulls in mpi-default-bin, i.e. 'mpirun') if it is missing. Idempotent.
set -euo pipefail
if command -v lmp >/dev/null 2>&1 && command -v mpirun >/dev/null 2>&1; then exit 0; fi
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null
$SUDO apt-get install -y -qq --no-install-recommends lammps openmpi-bin >/dev/null
command -v lmp >/dev/null 2>&1 || { echo "install.sh: lmp not found after install" >&2; exit 1; }
