#!/usr/bin/env bash
# The README's two commands (`make demo`, then `make test`) on a fresh, minimal Debian: a
# debootstrap minbase chroot with only git, make and ca-certificates added. Not part of CI.
#
#   tools/fresh-debian.sh [--keep] [--worktree] [--rebuild] SUITE [DIR]
#
#   SUITE       bookworm (Debian 12) or trixie (Debian 13)
#   DIR         where the chroot goes, emptied first (default $FRESH_DIR, else
#               /var/tmp/modalrub-fresh/SUITE)
#   --keep      leave the chroot (unmounted) in DIR after the run; enter it again with
#               `chroot DIR` after mounting /proc, /sys and /dev in it
#   --worktree  test this working tree as it is (tracked files plus untracked files that are
#               not ignored, committed afresh inside the chroot) instead of a `git clone` of the
#               committed HEAD; the same as FRESH_WORKTREE=1
#   --rebuild   debootstrap again instead of reusing the cached base
#
#   FRESH_SRC=PATH  take the project from the git repository PATH instead of the one this script
#               is in (its committed HEAD, or with --worktree its working tree)
#
# Run it as root on a Debian host (debootstrap is installed with apt-get if missing). The
# debootstrapped base of each suite is kept as FRESH_CACHE/SUITE-minbase.tar (default
# /var/tmp/modalrub-fresh/cache), so a rerun starts from it in seconds; delete the file or
# pass --rebuild to make it again.
#
# What the chroot takes from this host, so that it reaches the same package registries: the
# Debian entries of the host's apt sources (/etc/apt/sources.list, /etc/apt/sources.list.d/)
# with the host's suite names turned into SUITE's, on the same mirrors; the apt.conf.d files that
# no package owns and that set Acquire:: options (proxies and the like); the pip configuration
# (/etc/pip.conf, /etc/xdg/pip/, ~/.config/pip/, ~/.pip/) and the PIP_* and proxy environment
# variables; the local certificate authorities (/usr/local/share/ca-certificates/); /etc/hosts
# and /etc/resolv.conf. FRESH_MIRROR=URL overrides the Debian mirror.
#
# Prints each command's exit code and the pytest summary line, and exits non-zero if either
# command failed. The full output of both goes to stdout.
set -euo pipefail
# The script is one { ... } block, read whole before it runs: editing the file while it runs (a
# git pull) cannot change what a run does.
{
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; }
say() { printf 'fresh-debian: %s\n' "$*" >&2; }
die() { say "$*"; exit 1; }

keep=0
worktree=${FRESH_WORKTREE:-0}
rebuild=0
args=()
while (( $# )); do
    case "$1" in
        --keep) keep=1 ;;
        --worktree) worktree=1 ;;
        --rebuild) rebuild=1 ;;
        -h|--help) usage; exit 0 ;;
        -*) usage >&2; exit 2 ;;
        *) args+=("$1") ;;
    esac
    shift
done
(( ${#args[@]} >= 1 && ${#args[@]} <= 2 )) || { usage >&2; exit 2; }
suite=${args[0]}
[[ "$suite" == bookworm || "$suite" == trixie ]] || die "SUITE must be bookworm or trixie, not '$suite'"
root=${args[1]:-${FRESH_DIR:-/var/tmp/modalrub-fresh/$suite}}
cache=${FRESH_CACHE:-/var/tmp/modalrub-fresh/cache}
[[ $(id -u) -eq 0 ]] || die "run as root (debootstrap and chroot need it)"
repo=$(cd "${FRESH_SRC:-$(dirname "${BASH_SOURCE[0]}")/..}" && pwd)
git -C "$repo" rev-parse --git-dir >/dev/null 2>&1 || die "$repo is not a git repository"
mkdir -p "$(dirname "$root")" "$cache"
root=$(cd "$(dirname "$root")" && pwd)/$(basename "$root")
[[ "$root" != / && "$root" != "$repo"* ]] || die "DIR must not be / nor inside the repository"

# --- the host's apt sources -------------------------------------------------------------------

# shellcheck disable=SC1091
host_suite=$(. /etc/os-release && echo "${VERSION_CODENAME:-}")
[[ -n "$host_suite" ]] || die "cannot tell this host's Debian suite from /etc/os-release"

# Every enabled "deb" entry of the host's sources, one per line: URI SUITE COMPONENTS... ,
# from both the one-line (.list) and the deb822 (.sources) formats.
host_entries() {
    local f
    for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
        [[ -f "$f" ]] || continue
        awk '$1 == "deb" { i = 2; if ($2 ~ /^\[/) { while (i <= NF && $i !~ /\]$/) i++; i++ }
                           line = $i; for (j = i + 1; j <= NF; j++) line = line " " $j
                           print line }' "$f"
    done
    for f in /etc/apt/sources.list.d/*.sources; do
        [[ -f "$f" ]] || continue
        awk 'function flush() { if (types ~ /(^| )deb( |$)/ && enabled != "no")
                                    for (i = 1; i <= nu; i++) for (j = 1; j <= ns; j++)
                                        print uris[i], suites[j], comps
                                types = ""; comps = ""; enabled = ""; nu = 0; ns = 0 }
             /^[ \t]*#/ { next }
             /^[ \t]*$/ { flush(); next }
             /^[ \t]/ { next }
             { key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "") }
             key == "types" { types = $0 }
             key == "uris" { nu = split($0, uris, " ") }
             key == "suites" { ns = split($0, suites, " ") }
             key == "components" { comps = $0 }
             key == "enabled" { enabled = tolower($0) }
             END { flush() }' "$f"
    done
}

# SUITE's sources, one-line format: the host's Debian entries (suite H or H-something) with H
# turned into SUITE, on the same mirrors; other repositories (third-party suites) are left out.
suite_sources() {
    local uri s comps
    if [[ -n "${FRESH_MIRROR:-}" ]]; then
        printf 'deb %s %s main\ndeb %s %s-updates main\n' "$FRESH_MIRROR" "$suite" "$FRESH_MIRROR" "$suite"
        return
    fi
    host_entries | while read -r uri s comps; do
        case "$s" in
            "$host_suite") s=$suite ;;
            "$host_suite"-*) s=$suite-${s#"$host_suite"-} ;;
            *) continue ;;
        esac
        printf 'deb %s %s %s\n' "$uri" "$s" "$comps"
    done | awk '!seen[$0]++'
}

sources=$(suite_sources)
mirror=$(awk -v s="$suite" '$3 == s { print $2; exit }' <<< "$sources")
[[ -n "$mirror" ]] || die "no Debian '$host_suite' entry in this host's apt sources to derive $suite's from; set FRESH_MIRROR=URL"

# --- mounts and clean-up ----------------------------------------------------------------------

mounts_under() { awk -v r="$root" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/mounts; }

unmount_all() {
    local pid m
    # processes left running inside the chroot (a browser, a driver) would keep /dev busy
    for pid in $(ls /proc | grep -E '^[0-9]+$'); do
        [[ "$(readlink "/proc/$pid/root" 2>/dev/null)" == "$root" ]] && kill "$pid" 2>/dev/null || true
    done
    for m in dev sys proc; do
        mountpoint -q "$root/$m" 2>/dev/null && { umount -R "$root/$m" 2>/dev/null || umount -R -l "$root/$m"; }
    done
    [[ -z "$(mounts_under)" ]] || say "still mounted under $root: $(mounts_under | tr '\n' ' ')"
}

remove_root() {  # an earlier run's chroot (marked), or nothing: never another directory
    [[ -e "$root" ]] || return 0
    [[ -e "$root/.fresh-debian" || -z "$(ls -A "$root")" ]] \
        || die "$root is not empty and is not a chroot of this script: not deleting it"
    [[ -z "$(mounts_under)" ]] || die "not deleting $root: something is still mounted in it"
    rm -rf --one-file-system "$root"
}

on_exit() {
    local rc=$?
    unmount_all
    if (( keep )); then
        say "kept the chroot in $root"
    elif [[ -z "$(mounts_under)" ]]; then
        rm -rf --one-file-system "$root"
    fi
    exit "$rc"
}

# --- the base: minbase + git, make, ca-certificates ---------------------------------------------

base="$cache/$suite-minbase.tar"
remove_root
trap on_exit EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
mkdir -p "$root"
touch "$root/.fresh-debian"
if (( rebuild )) || [[ ! -f "$base" ]]; then
    if ! command -v debootstrap >/dev/null; then
        say "installing debootstrap on the host"
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq
        apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
    fi
    # debootstrap downloads with wget, which reads proxies from the environment, not apt's config
    if [[ -z "${http_proxy:-}" ]]; then
        eval "$(apt-config shell apt_http_proxy Acquire::http::Proxy)"
        [[ -n "${apt_http_proxy:-}" && "${apt_http_proxy,,}" != direct ]] && export http_proxy=$apt_http_proxy
    fi
    say "debootstrap --variant=minbase $suite (git, make, ca-certificates added)"
    debootstrap --variant=minbase --include=git,make,ca-certificates "$suite" "$root" "$mirror" \
        > "$cache/$suite-debootstrap.log" 2>&1 \
        || { tail -20 "$cache/$suite-debootstrap.log" >&2; die "debootstrap failed (log: $cache/$suite-debootstrap.log)"; }
    chroot "$root" apt-get clean
    tar -C "$root" -cf "$base.tmp" . && mv "$base.tmp" "$base"
    say "cached the base as $base"
else
    say "starting from the cached base $base"
    tar -C "$root" -xpf "$base"
fi

# --- what the chroot takes from the host ----------------------------------------------------------

copy_in() {  # copy_in PATH...: host paths to the same paths in the chroot, when they exist
    local p
    for p in "$@"; do
        [[ -e "$p" ]] || continue
        mkdir -p "$root$(dirname "$p")"
        rm -rf "${root:?}$p"
        cp -a -L "$p" "$root$p"
    done
}

rm -f "$root"/etc/apt/sources.list.d/*
keyring=/usr/share/keyrings/debian-archive-keyring.gpg
if [[ -f "$root$keyring" ]]; then
    sed "s|^deb |deb [signed-by=$keyring] |" <<< "$sources" > "$root/etc/apt/sources.list"
else
    printf '%s\n' "$sources" > "$root/etc/apt/sources.list"
fi
for f in /etc/apt/apt.conf.d/*; do
    [[ -f "$f" ]] && grep -q 'Acquire::' "$f" && ! dpkg -S "$f" >/dev/null 2>&1 && copy_in "$f"
done
copy_in /etc/hosts /etc/resolv.conf /etc/pip.conf /etc/xdg/pip
[[ -d "$HOME/.config/pip" ]] && { mkdir -p "$root/root/.config"; rm -rf "$root/root/.config/pip"; cp -a -L "$HOME/.config/pip" "$root/root/.config/pip"; }
[[ -d "$HOME/.pip" ]] && { rm -rf "$root/root/.pip"; cp -a -L "$HOME/.pip" "$root/root/.pip"; }
if compgen -G '/usr/local/share/ca-certificates/*' >/dev/null; then
    cp -a -L /usr/local/share/ca-certificates/. "$root/usr/local/share/ca-certificates/"
fi

mount -t proc proc "$root/proc"
mount --rbind /sys "$root/sys"
mount --rbind /dev "$root/dev"

# a clean environment: only the proxies and pip's own variables come along
envs=(HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8 TERM=dumb)
while IFS='=' read -r name _; do
    [[ "$name" =~ ^(https?_proxy|no_proxy|HTTPS?_PROXY|NO_PROXY|PIP_[A-Z_]+)$ ]] && envs+=("$name=${!name}")
done < <(env)
in_chroot() { chroot "$root" /usr/bin/env -i "${envs[@]}" /bin/bash -c "$1"; }

# (its "skipping ca-certificates.crt" warning is about the bundle itself, as on any Debian)
in_chroot 'set -o pipefail
           update-ca-certificates 2>&1 >/dev/null | { grep -v "skipping ca-certificates.crt" >&2 || true; }'

# --- the project --------------------------------------------------------------------------------

src=/root/modalrub
if (( worktree )); then
    say "copying the working tree of $repo (tracked and untracked-not-ignored files)"
    mkdir -p "$root$src"
    (cd "$repo" && git ls-files -z --cached --others --exclude-standard \
        | while IFS= read -r -d '' f; do [[ -e "$f" || -L "$f" ]] && printf '%s\0' "$f"; done \
        | tar --null -T - -cf -) | tar -C "$root$src" -xpf -
    git -C "$root$src" init -q
    git -C "$root$src" add -A
    git -C "$root$src" -c user.name=fresh-debian -c user.email=fresh-debian@localhost \
        commit -q -m "working tree of $repo"
else
    say "cloning the committed HEAD of $repo ($(git -C "$repo" rev-parse --short HEAD))"
    git clone -q "$repo" "$root$src"
fi

# --- the README's two commands --------------------------------------------------------------------

log_dir=$root/var/log/fresh-debian
mkdir -p "$log_dir"
run() {  # run NAME: `make NAME` in the project, its output to stdout and to a log
    local rc=0
    say "make $1 ($suite)"
    in_chroot "cd $src && make $1" 2>&1 | tee "$log_dir/make-$1.log" || rc=${PIPESTATUS[0]}
    return "$rc"
}
demo_rc=0; run demo || demo_rc=$?
test_rc=0; run test || test_rc=$?
summary=$(grep -E '^=*[ ]*[0-9]+ (passed|failed|error|errors|skipped|deselected)\b.* in [0-9.]+s' \
          "$log_dir/make-test.log" | tail -1 | sed -E 's/^=+ //; s/ =+$//' || true)
versions=$(in_chroot "cd $src && .venv/bin/python -c 'import sys, numpy, dolfinx
print(\"python\", sys.version.split()[0], \"numpy\", numpy.__version__, \"dolfinx\", dolfinx.__version__)'" 2>/dev/null \
           || echo "(no .venv to ask)")
echo
echo "fresh-debian: $suite ($(cat "$root/etc/debian_version")): $versions"
echo "fresh-debian: $suite: make demo exit $demo_rc, make test exit $test_rc${summary:+ ($summary)}"
exit $(( demo_rc == 0 && test_rc == 0 ? 0 : 1 ))
}
