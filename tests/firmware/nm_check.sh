#!/bin/sh
# nm check of the firmware core (issue 4): the library may use nothing from
# outside itself but memcpy/memset/memmove/memcmp and single-precision libm.
# No malloc/calloc/realloc/free, no stdio (printf, fprintf, puts, fopen, ...),
# no double-precision libm (sin cos sqrt exp log pow atan2 fabs floor ceil fmod ...).
# usage: nm_check.sh NM LIBRARY.a [--sanitizer-runtime]
# --sanitizer-runtime (the EXEMPLAR_SANITIZE build, docs/hardening.md): calls into
# the ASan/UBSan runtime (__asan_*, __ubsan_*) are allowed too; nothing else is.
nm=$1
lib=$2
sanitizer=${3:-}
case "$lib" in *core*) ;; *) echo "nm_check: $lib: the core library's path must contain 'core'"; exit 1 ;; esac
[ -f "$lib" ] || { echo "nm_check: $lib: no such file"; exit 1; }
defined=$("$nm" -g --defined-only "$lib" 2>/dev/null | awk 'NF >= 3 {print $3}' | sort -u)
undefined=$("$nm" -u "$lib" 2>/dev/null | awk '$1 == "U" {print $2}' | sort -u)
external=$(printf '%s\n' "$undefined" | grep -vxF "$(printf '%s\n' "$defined")" | grep -v '^$')
forbidden='malloc calloc realloc free printf fprintf sprintf snprintf vprintf puts putchar fputs fwrite fopen fclose
  __printf_chk __fprintf_chk __sprintf_chk __snprintf_chk
  sin cos tan asin acos atan atan2 sinh cosh tanh sqrt cbrt exp exp2 expm1 log log2 log10 log1p pow hypot
  fabs floor ceil round lround trunc fmod remainder modf frexp ldexp fmin fmax'
allowed='memcpy memset memmove memcmp sqrtf fabsf floorf ceilf roundf truncf sinf cosf tanf atan2f expf logf powf
  fmodf fminf fmaxf hypotf'
status=0
for s in $external; do
  if [ "$sanitizer" = --sanitizer-runtime ]; then
    case "$s" in __asan_*|__ubsan_*) continue ;; esac
  fi
  for f in $forbidden; do
    if [ "$s" = "$f" ]; then echo "nm_check: $lib uses forbidden symbol $s"; status=1; fi
  done
  ok=0
  for a in $allowed; do [ "$s" = "$a" ] && ok=1; done
  if [ $ok = 0 ]; then echo "nm_check: $lib uses $s, which is not on the core's allowed list"; status=1; fi
done
[ $status = 0 ] && echo "nm_check: $lib: external symbols: $(echo $external)"
exit $status
