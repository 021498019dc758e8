#!/usr/bin/env bash
# Installs the stereonav .deb on a robot over ssh and (re)starts the service.
#   flash/deploy.sh TARGET [--deb FILE] [--dry-run]
#     TARGET     ssh destination: [user@]host (the user needs sudo, or is root)
#     --deb      the package (default: the newest build/cross-aarch64/package/stereonav_*_arm64.deb)
#     --dry-run  print every step and run none of them
# Environment: SSH_OPTS (extra options for ssh and scp, e.g. "-p 2222 -i ~/.ssh/robot"),
#   DEPLOY_SUDO (default sudo, empty for root@ targets).
set -euo pipefail

usage() { sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; }

target="" deb="" dry_run=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --dry-run) dry_run=1 ;;
    --deb) [[ $# -ge 2 ]] || { echo "deploy: --deb needs a file" >&2; exit 2; }; deb=$2; shift ;;
    --deb=*) deb=${1#--deb=} ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "deploy: unknown option $1" >&2; usage >&2; exit 2 ;;
    *) [[ -z $target ]] || { echo "deploy: one TARGET only ($target, $1)" >&2; exit 2; }; target=$1 ;;
  esac
  shift
done
[[ -n $target ]] || { echo "deploy: TARGET missing" >&2; usage >&2; exit 2; }

if [[ -z $deb ]]; then
  root_dir=$(cd "$(dirname "$0")/.." && pwd)
  deb=$(ls -t "$root_dir"/build/cross-aarch64/package/stereonav_*_arm64.deb 2>/dev/null | head -n 1 || true)
  [[ -n $deb ]] || { echo "deploy: no .deb found: run 'make cross-test' or pass --deb FILE" >&2; exit 1; }
fi
if [[ ! -f $deb ]]; then
  # A dry run may describe a package that is not built yet; a real run may not.
  [[ $dry_run -eq 1 ]] || { echo "deploy: $deb: no such file" >&2; exit 1; }
fi
remote_deb="/tmp/$(basename "$deb")"
read -r -a ssh_opts <<< "${SSH_OPTS:-}"

# Each step is printed as the command line it runs; --dry-run stops there.
step() {
  printf '+ %s\n' "$*"
  [[ $dry_run -eq 1 ]] || "$@"
}
# A command on the target, as root: through sudo unless the ssh user is root (DEPLOY_SUDO overrides).
if [[ $target == root@* ]]; then sudo=${DEPLOY_SUDO-}; else sudo=${DEPLOY_SUDO-sudo}; fi
remote() { step ssh "${ssh_opts[@]}" "$target" "${sudo:+$sudo }sh -c '$*'"; }

echo "deploy: $deb -> $target$([[ $dry_run -eq 1 ]] && echo ' (dry run: nothing is done)')"
step scp "${ssh_opts[@]}" "$deb" "$target:$remote_deb"
# dpkg -i leaves missing dependencies unconfigured; apt-get -f installs them and finishes.
remote "dpkg -i $remote_deb || apt-get install -f -y"
remote "rm -f $remote_deb"
remote "systemctl daemon-reload && systemctl enable stereonav.service && systemctl restart stereonav.service"
remote "systemctl --no-pager status stereonav.service"
