#!/usr/bin/env bash
# The install, end to end (ctest: install_test): `cmake --install` of the build tree into a
# temporary prefix; the installed `nsr rollout` and `nsr snapshot` run from another folder,
# also after the prefix is moved; they read the installed data (a broken copy of the installed
# URDF is named in their error; NSR_BULLET_DATA_DIR overrides it); the public headers are under
# include/nsr_bullet/ and nothing of tests/ is; a tiny external CMake project finds the package,
# links nsr_bullet::sim and steps FetchPush; the installed Python package imports and steps.
# With NSR_WITH_RENDER=OFF in the environment (a build without rendering; ctest sets it) the
# installed `nsr snapshot` must refuse in one line instead, and nothing of render/ but
# render/camera.h may be installed.
# Usage: [NSR_WITH_RENDER=ON|OFF] install_test.sh BUILD_DIR SOURCE_DIR [PYTHON]
set -euo pipefail
build=$1
source=$2
python=${3:-}
with_render=${NSR_WITH_RENDER:-ON}
unset NSR_BULLET_DATA_DIR
scratch=$(mktemp -d /tmp/nsr_install_test.XXXXXX)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "install_test: FAILED: $*" >&2; exit 1; }

# --- The install --------------------------------------------------------------------------
cmake --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
prefix=$scratch/prefix
for path in bin/nsr lib/libnsr_sim.a lib/libnsr_rl.a lib/libnsr_io.a include/nsr_bullet/sim/fetch_env.h \
            include/nsr_bullet/rl/goal_env.h include/nsr_bullet/io/atomic_file_writer.h share/nsr-bullet/robots/fetch.urdf \
            share/nsr-bullet/experiments/plot.py lib/cmake/nsr_bullet/nsr_bulletConfig.cmake; do
  [ -e "$prefix/$path" ] || fail "$path is not installed"
done
[ -z "$(find "$prefix/include" -path '*tests*' -print -quit)" ] || fail "tests/ headers installed"
[ -z "$(find "$prefix/include" -path '*cli*' -print -quit)" ] || fail "cli/ headers installed"
if [ "$with_render" = OFF ]; then
  [ ! -e "$prefix/lib/libnsr_render.a" ] || fail "libnsr_render.a installed without rendering"
  [ "$(cd "$prefix/include/nsr_bullet/render" && echo *)" = "camera.h" ] \
    || fail "render/ headers other than camera.h installed without rendering"
  [ ! -e "$prefix/include/nsr_bullet/experiments/episode_video.h" ] \
    || fail "experiments/episode_video.h installed without rendering"
  ! grep -q "nsr_bullet::render" "$prefix/lib/cmake/nsr_bullet/nsr_bulletTargets.cmake" \
    || fail "nsr_bullet::render exported without rendering"
else
  [ -e "$prefix/lib/libnsr_render.a" ] || fail "lib/libnsr_render.a is not installed"
fi

# --- The installed program, from another folder, also after the prefix moved ---------------
mkdir "$scratch/elsewhere"
cd "$scratch/elsewhere"
"$prefix/bin/nsr" rollout --env FetchPush --episodes 2 --policy scripted > rollout.txt \
  || fail "installed nsr rollout: $(cat rollout.txt)"
grep -q "success_rate: 1.0000" rollout.txt || fail "installed nsr rollout: $(cat rollout.txt)"
mv "$prefix" "$scratch/moved"
prefix=$scratch/moved
if [ "$with_render" = OFF ]; then
  if "$prefix/bin/nsr" snapshot --env FetchPush --size 160x120 --out snapshot.png \
       > snapshot.txt 2>&1; then
    fail "installed nsr snapshot ran without rendering"
  fi
  [ "$(wc -l < snapshot.txt)" = 1 ] && grep -q "^nsr snapshot: error: this build has no rendering" \
    snapshot.txt || fail "installed nsr snapshot without rendering: $(cat snapshot.txt)"
  [ ! -e snapshot.png ] || fail "a PNG written without rendering"
else
  "$prefix/bin/nsr" snapshot --env FetchPush --size 160x120 --out snapshot.png \
    > snapshot.txt 2>&1 || fail "installed nsr snapshot: $(cat snapshot.txt)"
  [ "$(head -c 4 snapshot.png | od -An -tx1 | tr -d ' ')" = "89504e47" ] || fail "no PNG written"
fi
"$prefix/bin/nsr" rollout --env FetchReach --episodes 1 > moved.txt || fail "moved prefix"

# It reads the installed data: a broken installed URDF is what it names ...
urdf=$prefix/share/nsr-bullet/robots/fetch.urdf
cp "$urdf" "$scratch/fetch.urdf"
echo "<robot" > "$urdf"
if "$prefix/bin/nsr" rollout --env FetchPush --episodes 1 > broken.txt 2>&1; then
  fail "nsr ran with a broken installed URDF"
fi
grep -q "$urdf" broken.txt || fail "the error does not name the installed URDF: $(cat broken.txt)"
# ... unless NSR_BULLET_DATA_DIR names another data folder.
NSR_BULLET_DATA_DIR=$source "$prefix/bin/nsr" rollout --env FetchPush --episodes 1 > env.txt \
  || fail "NSR_BULLET_DATA_DIR=$source: $(cat env.txt)"

# --- A project of one's own: find_package(nsr_bullet), nsr_bullet::sim ----------------------
cmake -S "$source/tests/install/external_project" -B "$scratch/external" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > "$scratch/external.log" 2>&1 \
  || fail "external project configure: $(tail -20 "$scratch/external.log")"
cmake --build "$scratch/external" >> "$scratch/external.log" 2>&1 \
  || fail "external project build: $(tail -30 "$scratch/external.log")"
if "$scratch/external/step_fetch_push" > external_broken.txt 2>&1; then
  fail "the external program ran with a broken installed URDF (it did not use the package's data)"
fi
grep -q "$urdf" external_broken.txt || fail "external program: $(cat external_broken.txt)"
cp "$scratch/fetch.urdf" "$urdf"
"$scratch/external/step_fetch_push" > external.txt || fail "external program: $(cat external.txt)"
grep -Eq "^block [0-9.-]+ [0-9.-]+ [0-9.-]+$" external.txt || fail "external: $(cat external.txt)"

# --- The installed Python package --------------------------------------------------------------
if [ -n "$python" ] && [ -d "$prefix/lib/python3/dist-packages/nsr_bullet" ]; then
  PYTHONPATH=$prefix/lib/python3/dist-packages "$python" -c '
import nsr_bullet
env = nsr_bullet.FetchEnv("FetchPush")
obs, info = env.reset(seed=3)
obs, reward, terminated, truncated, info = env.step([0.1, 0.0, 0.0, 0.0])
assert obs["observation"].shape == (25,), obs["observation"].shape
assert nsr_bullet.__file__.startswith("'"$prefix"'"), nsr_bullet.__file__
' || fail "the installed Python package"
fi
echo "install_test: installed into a prefix, moved it, ran nsr rollout and snapshot from another" \
     "folder on the installed data, built and ran an external project on nsr_bullet::sim:" \
     "$(cat external.txt | tr '\n' ' ')"
