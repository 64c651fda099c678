#!/bin/sh
# The nm check's negative control: the library of nm_bad.c (malloc, free, sqrt,
# printf) must be refused, and refused by name (malloc and sqrt), not for some
# other reason. nm_check.sh only looks at a library whose path says "core", and
# the build keeps this one out of any such path (scans of the core's objects
# must not see it), so the check runs on a copy in a temporary "core" folder.
# usage: nm_check_control.sh NM LIBRARY.a [nm_check.sh options]
nm=$1
lib=$2
shift 2
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
mkdir "$d/core"
cp "$lib" "$d/core/"
out=$(sh "$(dirname "$0")/nm_check.sh" "$nm" "$d/core/$(basename "$lib")" "$@")
rc=$?
echo "$out"
[ "$rc" = 1 ] || { echo "nm_check_control: nm_check.sh exited $rc on a library using malloc and sqrt, not 1"; exit 1; }
for s in malloc sqrt; do
  echo "$out" | grep -q "uses forbidden symbol $s\$" || { echo "nm_check_control: $s was not named"; exit 1; }
done
echo "nm_check_control: the check refuses malloc and sqrt by name"
