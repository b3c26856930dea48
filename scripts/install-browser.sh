#!/usr/bin/env bash
# Install headless Chromium (Debian packages chromium and chromium-driver) for the browser
# test of the HTML replay. Needs root or password-less sudo; otherwise it says so and the
# browser test is skipped outside CI (in CI, CI=true, the test fails without a browser).
set -u
if command -v chromium >/dev/null 2>&1; then
  exit 0
fi
if [ "$(id -u)" -eq 0 ]; then
  SUDO=""
elif sudo -n true 2>/dev/null; then
  SUDO="sudo -n"
else
  echo "install-browser: not root and no password-less sudo: chromium not installed (browser test will be skipped)" >&2
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null && $SUDO apt-get install -y -qq --no-install-recommends chromium chromium-driver >/dev/null
if ! command -v chromium >/dev/null 2>&1; then
  echo "install-browser: apt-get did not provide chromium" >&2
  exit 1
fi
