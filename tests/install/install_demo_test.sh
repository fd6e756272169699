#!/bin/sh
# Installs cvd to a temporary prefix and runs `cvd demo` and `cvd run` from
# the prefix with the source and build trees out of reach: a working directory
# outside both, an environment without the build's variables and, where user
# namespaces are allowed, the two trees covered by empty file systems.
# Usage: install_demo_test.sh CMAKE BUILD_DIR SOURCE_DIR
set -eu
cmake_command=$1
build_dir=$(cd "$2" && pwd -P)
source_dir=$(cd "$3" && pwd -P)

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"

"$cmake_command" --install "$build_dir" --prefix "$prefix" > "$work/install.log"
cvd="$prefix/bin/cvd"
test -x "$cvd" || { echo "FAIL: $cvd was not installed"; exit 1; }

# The run directory's scene for `cvd run`, copied out of the source tree.
cp "$source_dir/scenes/demo.toml" "$work/demo.toml"

# Nothing the binary reads at run time may be a file of the source tree.
for f in meshes/box.geo compare/report.py compare/study_report.py scenes/demo.toml; do
  if strings "$cvd" | grep -F -q "$source_dir/$f"; then
    echo "FAIL: the installed binary names $source_dir/$f"
    exit 1
  fi
done

cat > "$work/run.sh" <<SCRIPT
set -eu
cd "$work"
"$cvd" demo -o "$work/run" > "$work/demo.out"
"$cvd" run "$work/demo.toml" -o "$work/run" > "$work/run.out"
SCRIPT

clean_env="env -i PATH=/usr/bin:/bin HOME=$work LANG=C.UTF-8"
if unshare -rm true 2>/dev/null; then
  hide="mount -t tmpfs cvd-hidden '$source_dir'"
  case "$build_dir" in
    "$source_dir"/*) ;;
    *) hide="$hide && mount -t tmpfs cvd-hidden '$build_dir'" ;;
  esac
  echo "source tree hidden: $source_dir (and the build tree $build_dir)"
  $clean_env unshare -rm sh -c "$hide && test ! -e '$source_dir/CMakeLists.txt' && sh '$work/run.sh'"
else
  echo "NOTE: user namespaces unavailable; the trees stay visible, cwd and environment are clean"
  $clean_env sh "$work/run.sh"
fi

report=$(tail -n 1 "$work/demo.out")
for f in "$report" "$work/run/compare/metrics.json"; do
  test -s "$f" || { echo "FAIL: the demo did not write $f"; cat "$work/demo.out"; exit 1; }
done
case "$report" in
  */report.html) ;;
  *) echo "FAIL: the demo's last line is not a report.html: $report"; exit 1 ;;
esac
# `cvd run` of the same scene in the same directory reuses the demo's results
# and prints the same report.
test "$(tail -n 1 "$work/run.out")" = "$report" || { echo "FAIL: cvd run printed $(tail -n 1 "$work/run.out")"; exit 1; }
python3 -c "import json,sys; m=json.load(open(sys.argv[1])); assert m, 'empty metrics'" "$work/run/compare/metrics.json"
echo "PASS: installed cvd wrote $report and compare/metrics.json without the source tree"
