#!/bin/sh
# fill-rules.sh: writes 99-graspd.rules from the template with this site's serial numbers (see udev/README.md).
# Usage: sh udev/fill-rules.sh --glove-serial SERIAL --exo-serial SERIAL [--exo-usb VID:PID]
#                              [--template udev/99-graspd.rules.in] [--output FILE (default: stdout)]
set -eu
template="$(dirname "$0")/99-graspd.rules.in"
output=-
glove_serial=
exo_serial=
exo_usb=0403:6001
die() { echo "fill-rules.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --glove-serial) glove_serial=${2-}; shift 2 ;;
    --exo-serial) exo_serial=${2-}; shift 2 ;;
    --exo-usb) exo_usb=${2-}; shift 2 ;;
    --template) template=${2-}; shift 2 ;;
    --output) output=${2-}; shift 2 ;;
    -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
    *) die "unknown option '$1'" ;;
  esac
done
# A udev match value is a glob: only plain serial characters, so a serial can never widen the match.
check_serial() {
  [ -n "$2" ] || die "$1 is required"
  case "$2" in *[!A-Za-z0-9._-]*) die "$1 '$2' has characters other than A-Z a-z 0-9 . _ -" ;; esac
}
check_serial --glove-serial "$glove_serial"
check_serial --exo-serial "$exo_serial"
case "$exo_usb" in
  [0-9a-f][0-9a-f][0-9a-f][0-9a-f]:[0-9a-f][0-9a-f][0-9a-f][0-9a-f]) ;;
  *) die "--exo-usb '$exo_usb' is not VID:PID in lower-case hex, like 0403:6001" ;;
esac
[ -r "$template" ] || die "cannot read the template $template"
exo_vid=${exo_usb%:*}
exo_pid=${exo_usb#*:}
filled=$(sed -e "s/@GLOVE_SERIAL@/$glove_serial/g" -e "s/@EXO_SERIAL@/$exo_serial/g" \
             -e "s/@EXO_VID@/$exo_vid/g" -e "s/@EXO_PID@/$exo_pid/g" "$template")
case "$filled" in *@*@*) die "the template has a placeholder this script does not fill" ;; esac
if [ "$output" = - ]; then
  printf '%s\n' "$filled"
else
  printf '%s\n' "$filled" > "$output.tmp" && mv "$output.tmp" "$output"
fi
