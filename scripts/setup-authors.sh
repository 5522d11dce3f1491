#!/usr/bin/env bash
# Installs what building the authors' code (asteyven/EDQD-GECCO2018, a modified roborobo3) needs on Debian/Ubuntu:
# a C++11 compiler, make, SDL2 with SDL2_image (the simulator links them even headless) and boost_serialization
# (the elite map's .dat files). Idempotent: packages already installed are not touched, and nothing is
# installed when all are present. Needs root (or sudo) only when something is missing. The authors' checkout itself
# is never fetched or copied here: the user names it (`--config authors_code=PATH`, docs/authors-arm.md).
set -euo pipefail
PACKAGES=(g++ make pkg-config libsdl2-dev libsdl2-image-dev libboost-serialization-dev)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  exit 0
fi
command -v apt-get >/dev/null 2>&1 || {
  echo "setup-authors.sh: missing packages ${missing[*]} and no apt-get here; install them by hand" >&2
  exit 1
}
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
