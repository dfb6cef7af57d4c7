#!/usr/bin/env bash
# System packages for headless SAPIEN rendering. Idempotent; detect, don't force:
# - a machine whose Vulkan loader already finds a supported device (e.g. an NVIDIA driver) is left alone;
# - on Debian without one, Mesa's lavapipe CPU driver is installed from bookworm-backports, because
#   bookworm's own Mesa 22.3 lacks descriptorBindingPartiallyBound and SAPIEN then finds no device.
set -euo pipefail

log() { echo "[setup-system] $*"; }

have_nvidia() { command -v nvidia-smi >/dev/null 2>&1 && nvidia-smi -L >/dev/null 2>&1; }
lavapipe_ok() {
  [ -f /usr/share/vulkan/icd.d/lvp_icd.json ] || return 1
  # Mesa >= 23 is needed; bookworm's 22.3 does not work.
  local v
  v=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || echo 0)
  dpkg --compare-versions "$v" ge 23 && dpkg-query -W libvulkan1 >/dev/null 2>&1 \
    && dpkg-query -W libx11-6 >/dev/null 2>&1
}

if have_nvidia; then
  log "NVIDIA driver present; no CPU Vulkan driver needed."
  exit 0
fi
if lavapipe_ok; then
  log "lavapipe (Mesa >= 23) already installed."
  exit 0
fi
if ! command -v apt-get >/dev/null 2>&1; then
  log "no apt-get: install a Vulkan driver (Mesa >= 23 lavapipe, or a GPU driver) yourself." >&2
  exit 1
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
. /etc/os-release
if [ "${VERSION_CODENAME:-}" = "bookworm" ]; then
  src=/etc/apt/sources.list.d/pigi-backports.sources
  if [ ! -f "$src" ]; then
    log "adding bookworm-backports"
    # Same mirror and keyring as the stock deb822 source.
    uri=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
    [ -n "$uri" ] || uri=http://deb.debian.org/debian
    printf 'Types: deb\nURIs: %s\nSuites: bookworm-backports\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' "$uri" | $SUDO tee "$src" >/dev/null
  fi
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq -t bookworm-backports mesa-vulkan-drivers
else
  $SUDO apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq mesa-vulkan-drivers
fi
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libvulkan1 libx11-6
log "installed: mesa-vulkan-drivers $(dpkg-query -W -f='${Version}' mesa-vulkan-drivers)"
