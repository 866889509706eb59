#!/usr/bin/env bash
# Installs Debian's Slurm (slurm-wlm: slurmctld, slurmd, the client commands) and munge, the optional group for
# scripts/slurm/ (local_cluster.sh, selftest.sh). Neither the build nor the other tests need them; the packages'
# services are not started or enabled here (local_cluster.sh runs its own daemons). Idempotent, non-interactive.
set -euo pipefail
packages=(slurm-wlm munge)
# shellcheck source=scripts/lib/apt_install.sh
source "$(dirname "$0")/../lib/apt_install.sh"
install_missing "${packages[@]}"
