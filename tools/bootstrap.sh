#!/usr/bin/env bash
# Installs what the build and the tests need, idempotently:
#   1. Debian packages listed in tools/apt-packages.txt (only the missing ones;
#      as root it runs apt-get, otherwise it prints the exact line and stops);
#   2. the project .venv with the pinned wheels of tools/requirements.txt
#      (re-installed only when that file changes);
#   3. the project's own Python distribution, python/ (packages `exemplar` and
#      the build-generated `exemplar_lcm`), installed editable:
#      `pip install -e python` (again only when python/pyproject.toml changes).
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
rm -f "$site/exemplar-tools.pth"  # what bootstrap wrote before python/ was a package
stamp="$venv/.exemplar-editable"
want="$root/python $(sha256sum "$root/python/pyproject.toml" | cut -d' ' -f1)"
if [[ ! -f $stamp || $(cat "$stamp") != "$want" ]] || ! ls "$site"/__editable__.exemplar-*.pth >/dev/null 2>&1; then
  echo "bootstrap: pip install -e python" >&2
  "$venv/bin/python" -m pip install -q -e "$root/python"
  echo "$want" > "$stamp"
fi

# The wheel's lcm-gen must be the one the build uses (Debian's 1.3.1 may sit in /usr).
[[ -x $venv/bin/lcm-gen ]] || { echo "bootstrap: $venv/bin/lcm-gen missing after install" >&2; exit 1; }
