#!/usr/bin/env bash
# Builds an arm64 (aarch64) Debian 12 sysroot for cross-compiling stereonav: the same -dev libraries
# the host build uses, fetched as arm64 .debs and unpacked into a folder. The host's apt and dpkg are
# untouched: apt runs with its own configuration, sources, lists, cache and an empty dpkg status file
# (multiarch on the host would swap the host's libopencv-dev for the arm64 one).
#
#   toolchains/make-sysroot.sh [SYSROOT]     default: build/sysroot-aarch64
#
# Idempotent and cached: a stamp file in SYSROOT holds the hash of the package list (and of this
# script); when it matches, nothing is done. Downloaded .debs are kept in $STEREONAV_SYSROOT_CACHE
# (default SYSROOT.cache), so a rebuild after a list change fetches only what is new.
# The mirror is whatever the host's apt sources name: nothing is hard-coded here.
set -euo pipefail

root_dir=$(cd "$(dirname "$0")/.." && pwd)
sysroot=${1:-$root_dir/build/sysroot-aarch64}
mkdir -p "$sysroot"
sysroot=$(cd "$sysroot" && pwd)
cache=${STEREONAV_SYSROOT_CACHE:-$sysroot.cache}
mkdir -p "$cache"
cache=$(cd "$cache" && pwd)

# The -dev packages of the host build (toolchains/install-deps.sh), for arm64. libc6-dev and
# libstdc++-12-dev match the cross compiler (gcc 12), so headers and libraries all come from here.
packages=(
  libc6-dev libstdc++-12-dev
  libeigen3-dev zlib1g-dev libzstd-dev libpng-dev libboost-dev
  libopencv-dev
  libaravis-dev libuvc-dev libusb-1.0-0-dev libturbojpeg0-dev
  libgpiod-dev
  libgtest-dev libgmock-dev libbenchmark-dev
)

stamp=$sysroot/.stereonav-sysroot.stamp
hash=$( { printf '%s\n' "${packages[@]}"; cat "$0"; } | sha256sum | cut -d' ' -f1)
if [[ -f $stamp && $(cat "$stamp") == "$hash" ]]; then
  echo "sysroot: up to date ($sysroot)"
  exit 0
fi
start=$SECONDS

# --- a private apt for arm64 --------------------------------------------------------------------
apt_dir=$cache/apt
mkdir -p "$apt_dir"/{sources.list.d,lists/partial,archives/partial,dpkg,preferences.d}
: > "$apt_dir/dpkg/status"
: > "$apt_dir/sources.list"
# The host's enabled sources, copied: apt's own configuration makes them arm64-only.
for f in /etc/apt/sources.list.d/*.sources /etc/apt/sources.list.d/*.list; do
  [[ -f $f ]] && cp "$f" "$apt_dir/sources.list.d/"
done
[[ -f /etc/apt/sources.list ]] && cp /etc/apt/sources.list "$apt_dir/sources.list"
cat > "$apt_dir/apt.conf" <<EOF
APT::Architecture "arm64";
APT::Architectures { "arm64"; };
APT::Install-Recommends "false";
APT::Get::AllowUnauthenticated "false";
Dir::State "$apt_dir";
Dir::State::Lists "$apt_dir/lists";
Dir::State::status "$apt_dir/dpkg/status";
Dir::Cache "$apt_dir";
Dir::Cache::archives "$cache/debs";
Dir::Etc::SourceList "$apt_dir/sources.list";
Dir::Etc::SourceParts "$apt_dir/sources.list.d";
Dir::Etc::Preferences "$apt_dir/preferences";
Dir::Etc::PreferencesParts "$apt_dir/preferences.d";
Dir::Etc::Parts "$apt_dir/apt.conf.d";
Dir::Log "$apt_dir";
EOF
mkdir -p "$apt_dir/apt.conf.d" "$cache/debs/partial"
export APT_CONFIG=$apt_dir/apt.conf

echo "sysroot: apt-get update (arm64 lists in $apt_dir)"
apt-get -qq update
# With an empty status file apt takes nothing as installed, so --download-only fetches the whole
# dependency closure (exact names and versions resolved by apt itself).
echo "sysroot: downloading the closure of ${#packages[@]} packages"
apt-get -qq -y --download-only install "${packages[@]}" >/dev/null

# --- unpack -------------------------------------------------------------------------------------
# A fresh tree each time the list changes: files of dropped packages do not linger.
find "$sysroot" -mindepth 1 -maxdepth 1 -exec rm -rf {} +
# Debian 12 is merged-/usr: /lib, /bin, /sbin are links into /usr (ld-linux is looked up as /lib/...).
mkdir -p "$sysroot"/usr/{lib,bin,sbin}
for d in lib bin sbin; do ln -s usr/$d "$sysroot/$d"; done
n=0
for deb in "$cache"/debs/*.deb; do
  # dpkg-deb -x would replace the /lib link by a directory: unpack through tar, keeping the links.
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$sysroot" --keep-directory-symlink --no-same-owner
  n=$((n + 1))
done

# Absolute links (libfoo.so -> /lib/aarch64-linux-gnu/libfoo.so.1) would point into the host:
# make every one relative inside the sysroot.
fixed=0
while IFS= read -r -d '' link; do
  target=$(readlink "$link")
  [[ $target == /* ]] || continue
  rel=$(realpath -m --relative-to="$(dirname "$link")" "$sysroot$target")
  ln -sfn "$rel" "$link"
  fixed=$((fixed + 1))
done < <(find "$sysroot" -type l -print0)

# update-alternatives runs from postinst scripts, which an unpacked sysroot never runs: on a real
# system libblas.so.3 / liblapack.so.3 (needed by OpenCV's core) are links via /etc/alternatives.
for alt in blas lapack; do
  for lib in "$sysroot"/usr/lib/aarch64-linux-gnu/$alt/lib$alt.so*; do
    [[ -e $lib ]] || continue
    link=$sysroot/usr/lib/aarch64-linux-gnu/$(basename "$lib")
    [[ -e $link ]] || ln -s "$alt/$(basename "$lib")" "$link"
  done
done

# Debian's libgtest-dev ships sources only for some architectures; bookworm's arm64 one has static
# libraries, which is all the tests need. Check rather than assume.
for lib in libgtest.a libgtest_main.a libgmock.a; do
  [[ -f $sysroot/usr/lib/aarch64-linux-gnu/$lib ]] || { echo "sysroot: $lib missing" >&2; exit 1; }
done

echo "$hash" > "$stamp"
echo "sysroot: $n packages unpacked, $fixed absolute links made relative, $(du -sh "$sysroot" | cut -f1)" \
     "in $((SECONDS - start)) s ($sysroot)"
