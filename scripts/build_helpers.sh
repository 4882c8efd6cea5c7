# Shell functions shared by setup.sh, sanitize.sh and tsan.sh (sourced, not run).

# install_missing TAG PACKAGE...: apt-get installs the Debian packages that are
# not installed yet (with sudo when not root), saying which under TAG.
install_missing() {
  local tag=$1
  shift
  local missing=() package
  for package in "$@"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
  done
  if ((${#missing[@]})); then
    echo "$tag: installing ${missing[*]}"
    local sudo=""
    if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

# Sets the array `launcher` to ccache's CMake launcher where ccache is installed
# (paths taken relative to the checkout, so that clones share the cache), else
# to nothing: ccache makes rebuilds, and CI on a machine that built before, fast.
set_ccache_launcher() {
  launcher=()
  if command -v ccache >/dev/null 2>&1; then
    export CCACHE_BASEDIR="$PWD"
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  fi
}
