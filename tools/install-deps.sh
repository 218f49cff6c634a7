#!/bin/sh
# Installs amcik's build dependencies, libyaml, cmocka and cairo
# (development files and pkg-config), with the system's package manager.  Called by the
# Makefile when pkg-config cannot find them; safe to run by hand.
set -u

say() { echo "amcik: $*" >&2; }

if [ "$(id -u)" -eq 0 ]; then SUDO=""; else SUDO="sudo"; fi

run() {
    say "running: $*"
    "$@"
}

if command -v apt-get >/dev/null 2>&1; then
    say "installing libyaml-dev, libcmocka-dev, libcairo2-dev and pkg-config with apt-get"
    run $SUDO apt-get update -qq || true
    run $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libyaml-dev libcmocka-dev libcairo2-dev pkg-config && exit 0
    say "apt-get failed; run: $SUDO apt-get install libyaml-dev libcmocka-dev libcairo2-dev pkg-config"
    exit 1
elif command -v dnf >/dev/null 2>&1; then
    say "installing libyaml-devel, libcmocka-devel, cairo-devel and pkgconf with dnf"
    run $SUDO dnf install -y libyaml-devel libcmocka-devel cairo-devel pkgconf && exit 0
    say "dnf failed; run: $SUDO dnf install libyaml-devel libcmocka-devel cairo-devel pkgconf"
    exit 1
elif command -v brew >/dev/null 2>&1; then
    say "installing libyaml, cmocka, cairo and pkg-config with brew"
    run brew install libyaml cmocka cairo pkg-config && exit 0
    say "brew failed; run: brew install libyaml cmocka cairo pkg-config"
    exit 1
fi
say "no known package manager; install libyaml, cmocka and cairo with their pkg-config files, e.g.:"
say "  apt-get install libyaml-dev libcmocka-dev libcairo2-dev pkg-config"
exit 1
