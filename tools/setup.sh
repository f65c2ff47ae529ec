#!/usr/bin/env bash
# One-command set-up of modalrub on a Debian 12 or 13 machine (root, package registries only).
#
#   tools/setup.sh          Debian FEniCSx stack + .venv with the runtime packages
#   tools/setup.sh --test   the same, plus the test tools (pytest, ruff, chromium for the report test)
#
# Idempotent: when nothing it depends on changed, a second run only checks (a few seconds).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$here"
want_test=0
[[ "${1:-}" == "--test" ]] && want_test=1

# libegl1 + libegl-mesa0: the EGL library (and Mesa's software driver behind it) that PyPI's VTK
# wheel needs to render off-screen without a display; a minimal Debian system has neither.
apt_pkgs=(python3-dolfinx-real python3-petsc4py python3-slepc4py python3-gmsh python3-meshio
          python3-venv python3-pip libegl1 libegl-mesa0)
(( want_test )) && apt_pkgs+=(chromium chromium-driver)

say() { printf 'setup: %s\n' "$*"; }

missing=()
for p in "${apt_pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if (( ${#missing[@]} )); then
    if [[ $(id -u) -ne 0 ]]; then
        say "missing Debian packages: ${missing[*]} (run as root, or install them with apt-get)" >&2
        exit 1
    fi
    say "installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

sys_py=/usr/bin/python3
venv=.venv
# numpy must stay Debian's: a newer one breaks Debian's petsc4py ("numpy.dtype size changed").
np_version=$("$sys_py" -c 'import numpy; print(numpy.__version__)')
extras=""
(( want_test )) && extras="[test]"
stamp_key=$(printf '%s\n' "$np_version" "$extras" "$("$sys_py" -V)" | cat - pyproject.toml tools/setup.sh \
            | sha256sum | cut -c1-16)
stamp="$venv/.modalrub-setup-$stamp_key"

if [[ -f "$stamp" ]] && "$venv/bin/python" -c 'import numba, doit, distributed, modalrub' 2>/dev/null; then
    say "up to date ($venv, numpy $np_version)"
    exit 0
fi

if [[ ! -x "$venv/bin/python" ]] || ! "$venv/bin/python" -c 'import sys; sys.exit(sys.base_prefix != "/usr")'; then
    say "creating $venv on $("$sys_py" -V) with Debian's site packages"
    rm -rf "$venv"
    "$sys_py" -m venv --system-site-packages "$venv"
fi
printf 'numpy==%s\n' "$np_version" > "$venv/constraints.txt"
say "installing Python packages into $venv (numpy pinned to $np_version)"
# pip's errors only (-qq: not its page of per-package index warnings); no --log, with which pip
# prints its warnings again. A failure shows pip's errors, the command to see everything, and
# exits 1.
pip_args=(install --progress-bar off --disable-pip-version-check
          -c "$venv/constraints.txt" -e ".$extras")
if ! "$venv/bin/python" -m pip -qq "${pip_args[@]}"; then
    say "pip could not install the Python packages (errors above; all of pip's output:" \
        "$venv/bin/python -m pip ${pip_args[*]})" >&2
    exit 1
fi
"$venv/bin/python" -c 'import numpy, numba, doit, scipy, distributed; print("setup: numpy", numpy.__version__, "numba", numba.__version__, "distributed", distributed.__version__)'
rm -f "$venv"/.modalrub-setup-*
touch "$stamp"
say "done"
