#!/usr/bin/env bash
# Install the system packages Gunbu needs when they are missing (Debian/Ubuntu, apt-get).
#   scripts/sysdeps.sh demo   fluidsynth + a General MIDI SoundFont (the show's audio)
#   scripts/sysdeps.sh test   the same, plus Debian's chromium for the viewer's browser tests and
#                             ffmpeg for 'gunbu render' (Chromium steps the viewer, ffmpeg encodes)
set -euo pipefail
want="${1:-demo}"
missing=()
command -v fluidsynth >/dev/null 2>&1 || missing+=(fluidsynth)
ls /usr/share/sounds/sf2/*.sf2 >/dev/null 2>&1 || missing+=(timgm6mb-soundfont)
command -v node >/dev/null 2>&1 || missing+=(nodejs npm)
if [ "$want" = "test" ]; then
  command -v chromium >/dev/null 2>&1 || missing+=(chromium)
  command -v pdftoppm >/dev/null 2>&1 || missing+=(poppler-utils)
  command -v ffmpeg >/dev/null 2>&1 || missing+=(ffmpeg)
fi
if [ "${#missing[@]}" -eq 0 ]; then
  exit 0
fi
echo "gunbu: installing system packages: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "gunbu: please install as root: apt-get install ${missing[*]}" >&2; exit 1; fi
fi
if ! command -v apt-get >/dev/null 2>&1; then
  echo "gunbu: apt-get not found; install these packages with your system's package manager: ${missing[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
