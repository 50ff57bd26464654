#!/usr/bin/env bash
# Debian packages the tests use: chromium and chromium-driver (the play page in a real headless
# browser) and espeak-ng (the robot's voice, heard as WAV files). Installed when missing and when
# run as root; otherwise says which are missing (those tests are then skipped).
set -euo pipefail
need=()
command -v chromium >/dev/null 2>&1 || need+=(chromium)
command -v chromedriver >/dev/null 2>&1 || need+=(chromium-driver)
command -v espeak-ng >/dev/null 2>&1 || need+=(espeak-ng)
[ "${#need[@]}" -eq 0 ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    echo "[setup] apt-get install ${need[*]}" >&2
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}"; } \
        >/tmp/rps-apt.log 2>&1 || echo "[setup] apt-get could not install ${need[*]} (see /tmp/rps-apt.log): their tests are skipped" >&2
else
    echo "[setup] missing Debian packages (their tests are skipped): ${need[*]}" >&2
fi
