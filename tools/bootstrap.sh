#!/usr/bin/env bash
# Installs what the build and the tests need, idempotently:
#   1. Debian packages listed in tools/apt-packages.txt (only the missing ones;
#      as root it runs apt-get, otherwise it prints the exact line and stops);
#   2. the project .venv with the pinned wheels of tools/requirements.txt
#      (re-installed only when that file changes), and a .pth file that puts
#      tools/ (the `exemplar` package) and the generated LCM Python types
#      (build/lcmtypes/python, `exemplar_lcm`) on the venv's path.
# Safe to run on every `make`: when everything is there it prints nothing.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
venv="$root/.venv"

missing=()
while read -r pkg; do
  [[ -z $pkg || $pkg == \#* ]] && continue
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done < "$root/tools/apt-packages.txt"

if ((${#missing[@]})); then
  line="apt-get update && apt-get install -y --no-install-recommends ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "bootstrap: missing Debian packages; run as root:" >&2
    echo "  $line" >&2
    exit 1
  fi
  echo "bootstrap: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

python=${PYTHON:-python3}
stamp="$venv/.requirements.sha256"
want=$(sha256sum "$root/tools/requirements.txt" | cut -d' ' -f1)
if [[ ! -x $venv/bin/python || ! -f $stamp || $(cat "$stamp") != "$want" ]]; then
  echo "bootstrap: preparing $venv" >&2
  [[ -x $venv/bin/python ]] || "$python" -m venv "$venv"
  "$venv/bin/python" -m pip install -q -r "$root/tools/requirements.txt"
  echo "$want" > "$stamp"
fi

site=$("$venv/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
pth="$site/exemplar-tools.pth"
want_pth=$(printf '%s\n%s' "$root/tools" "$root/build/lcmtypes/python")
[[ -f $pth && $(cat "$pth") == "$want_pth" ]] || echo "$want_pth" > "$pth"

# The wheel's lcm-gen must be the one the build uses (Debian's 1.3.1 may sit in /usr).
[[ -x $venv/bin/lcm-gen ]] || { echo "bootstrap: $venv/bin/lcm-gen missing after install" >&2; exit 1; }
