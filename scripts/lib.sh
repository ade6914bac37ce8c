# Helpers sourced by the other scripts (not run on its own).

log() { printf '\033[1m[jetfield]\033[0m %s\n' "$*" >&2; }
die() { printf '\033[1;31m[jetfield] error:\033[0m %s\n' "$*" >&2; exit 1; }

# hash_paths PATH...: one sha256 over the names and contents of every file under PATHs
# (missing paths are skipped), stable across machines (sorted in the C locale).
hash_paths() {
  local existing=() p
  for p in "$@"; do [[ -e $p ]] && existing+=("$p"); done
  if ((${#existing[@]} == 0)); then echo none; return; fi
  find "${existing[@]}" -type f -not -name '*.stamp' -print0 \
    | LC_ALL=C sort -z \
    | xargs -0 sha256sum \
    | sha256sum \
    | cut -d' ' -f1
}

# stamp_ok FILE HASH: true when FILE holds HASH.
stamp_ok() { [[ -f $1 && "$(cat "$1")" == "$2" ]]; }
