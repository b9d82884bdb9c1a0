#!/usr/bin/env bash
# Install the system packages Gunbu needs when they are missing (Debian/Ubuntu, apt-get).
#   scripts/sysdeps.sh demo   fluidsynth + a General MIDI SoundFont (the show's audio), a CJK font
#   scripts/sysdeps.sh test   the same, plus Debian's chromium for the viewer's browser tests and
#                             QLC+ (qlcplus), which the lights.qxw tests open headless, and
#                             ffmpeg for 'gunbu render' (Chromium steps the viewer, ffmpeg encodes)
#   scripts/sysdeps.sh bench  the same, plus a second General MIDI SoundFont (FluidR3_GM), so
#                             bench/bench_audio.py renders each song with two different synthesiser sounds
set -euo pipefail
want="${1:-demo}"
missing=()
command -v fluidsynth >/dev/null 2>&1 || missing+=(fluidsynth)
ls /usr/share/sounds/sf2/*.sf2 >/dev/null 2>&1 || missing+=(timgm6mb-soundfont)
command -v node >/dev/null 2>&1 || missing+=(nodejs npm)
if [ "$want" = "bench" ]; then
  ls /usr/share/sounds/sf2/FluidR3_GM.sf2 >/dev/null 2>&1 || missing+=(fluid-soundfont-gm)
fi
# A CJK-capable font for the sheets' Japanese (Chinese, Korean) song titles and move names
# (gunbu/fonts.py also takes IPA Gothic and the other usual ones).
has_cjk_font() {
  local f
  for f in /usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc /usr/share/fonts/opentype/ipafont-gothic/ipag.ttf; do
    [ -e "$f" ] && return 0
  done
  [ -n "$(fc-list :lang=ja 2>/dev/null)" ]
}
has_cjk_font || missing+=(fonts-noto-cjk)
if [ "$want" = "test" ] || [ "$want" = "bench" ]; then
  command -v chromium >/dev/null 2>&1 || missing+=(chromium)
  command -v pdftoppm >/dev/null 2>&1 || missing+=(poppler-utils)
  command -v qlcplus >/dev/null 2>&1 || missing+=(qlcplus)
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
