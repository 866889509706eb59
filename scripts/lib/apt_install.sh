# shellcheck shell=bash
# Sourced by scripts/install-deps.sh and scripts/slurm/install-slurm.sh: install_missing PACKAGE... installs, with
# apt-get, those of the Debian packages that are not installed yet (sudo when not root). Non-interactive.
install_missing() {
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]})) || return 0
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}
