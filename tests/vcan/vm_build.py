#!/usr/bin/env python3
"""Prepare the CAN test VM under build/vcan/ (idempotent; run by tests/vcan/run.sh).

  1. Debian's stock kernel (the package linux-image-amd64 points at), fetched with
     `apt-get download` and unpacked, never installed: build/vcan/kernel/<version>/
  2. its uncompressed vmlinux (the vmlinuz payload is xz), which `-M microvm` boots
     straight through PVH: build/vcan/kernel/<version>/vmlinux
  3. an initramfs (newc cpio, uncompressed: TCG decompresses slowly) with the
     static busybox, tests/vcan/init.sh as /init and the few modules the tests
     need plus their dependencies from modules.dep: virtio-mmio, 9p, can,
     can-raw, can-dev, vcan, can-isotp: build/vcan/initramfs-<version>.cpio

Prints `KERNEL=... INITRD=... VERSION=...` for run.sh. Everything it needs is
in tools/apt-packages.txt (qemu-system-x86, busybox-static, can-utils); the
kernel is the one thing it downloads, once. Errors say what is missing.
"""
import fcntl
import hashlib
import lzma
import os
import pathlib
import re
import shutil
import subprocess
import sys

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
CACHE = pathlib.Path(os.environ.get("EXEMPLAR_VCAN_CACHE", ROOT / "build" / "vcan"))
MODULES = ["virtio_mmio", "9pnet_virtio", "9p", "can", "can-raw", "can-dev", "vcan", "can-isotp"]
BUSYBOX = pathlib.Path("/bin/busybox")


def die(msg):
    print(f"vcan-vm: {msg}", file=sys.stderr)
    sys.exit(2)


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def kernel_package():
    """The versioned image package that the meta package linux-image-amd64 depends on."""
    for attempt in range(2):
        r = run(["apt-cache", "depends", "linux-image-amd64"])
        for line in r.stdout.splitlines():
            line = line.strip()
            if line.startswith("Depends:") and "linux-image-" in line:
                return line.split()[-1]
        if attempt == 0 and os.geteuid() == 0:
            print("vcan-vm: apt lists have no linux-image-amd64; running apt-get update", file=sys.stderr)
            run(["apt-get", "update", "-qq"])
    die("apt-cache knows no linux-image-amd64 (run `apt-get update` as root); "
        f"apt-cache said: {r.stderr.strip() or r.stdout.strip() or 'nothing'}")


def fetch_kernel():
    """Return the unpacked kernel dir of an already cached kernel, or download one."""
    kroot = CACHE / "kernel"
    cached = sorted(p for p in kroot.glob("*") if (p / "vmlinux").is_file() and (p / "ok").is_file())
    if cached and module_closure(cached[-1] / "modules", missing_ok=True) is not None:
        return cached[-1]
    pkg = kernel_package()
    dl = CACHE / "download"
    dl.mkdir(parents=True, exist_ok=True)
    for deb in dl.glob("*.deb"):
        deb.unlink()
    r = run(["apt-get", "download", pkg], cwd=dl)
    debs = list(dl.glob(f"{pkg}_*.deb"))
    if r.returncode or not debs:
        die(f"`apt-get download {pkg}` failed: {r.stderr.strip()}")
    version = pkg.removeprefix("linux-image-")
    kdir = kroot / version
    if kdir.exists():
        shutil.rmtree(kdir)
    (kdir / "x").mkdir(parents=True)
    r = run(["dpkg-deb", "-x", str(debs[0]), str(kdir / "x")])
    if r.returncode:
        die(f"dpkg-deb -x {debs[0]} failed: {r.stderr.strip()}")
    vmlinuz = next((kdir / "x" / "boot").glob("vmlinuz-*"), None)
    if vmlinuz is None:
        die(f"{debs[0]} has no boot/vmlinuz-*")
    (kdir / "vmlinux").write_bytes(extract_vmlinux(vmlinuz.read_bytes()))
    # Keep only what the VM uses: the needed modules and the config (the deb unpacks to ~450 MB).
    full = next((kdir / "x" / "lib" / "modules").iterdir())
    for rel in module_closure(full):
        (kdir / "modules" / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(full / rel, kdir / "modules" / rel)
    shutil.copy(next((kdir / "x" / "boot").glob("config-*")), kdir / "config")
    shutil.rmtree(kdir / "x")
    debs[0].unlink()
    (kdir / "ok").write_text(pkg + "\n")
    return kdir


def extract_vmlinux(image):
    """Uncompress the ELF vmlinux from a bzImage (xz payload, as Debian builds it)."""
    magic = b"\xfd7zXZ\x00"
    pos = image.find(magic)
    while pos >= 0:
        try:
            out = lzma.LZMADecompressor(format=lzma.FORMAT_XZ).decompress(image[pos:])
            if out[:4] == b"\x7fELF":
                return out
        except lzma.LZMAError:
            pass
        pos = image.find(magic, pos + 1)
    die("no xz-compressed ELF payload found in the kernel image (not a Debian xz bzImage?)")


def ko_depends(data):
    """The `depends=` list of a module's .modinfo (the deb ships no modules.dep: depmod makes it)."""
    m = re.search(rb"(?:^|\0)depends=([^\0]*)\0", data)
    return [d for d in m.group(1).decode().split(",") if d] if m else []


def module_closure(moddir, missing_ok=False):
    """Module paths (relative to moddir) for MODULES and their dependencies, dependencies first."""
    by_name = {p.name.removesuffix(".ko").replace("_", "-"): p.relative_to(moddir)
               for p in (moddir / "kernel").rglob("*.ko")}
    order = []

    def visit(name, chain):
        path = by_name.get(name.replace("_", "-"))
        if path is None:
            if missing_ok:
                raise LookupError(name)
            die(f"kernel module {name} (needed by {' <- '.join(chain) or 'the tests'}) is not in {moddir}")
        if path in order:
            return
        for dep in ko_depends((moddir / path).read_bytes()):
            visit(dep, [name] + chain)
        order.append(path)

    try:
        for name in MODULES:
            visit(name, [])
    except LookupError:
        return None  # a cached kernel kept too few modules: fetch it again
    return order


class Cpio:
    """Minimal newc writer (no cpio binary needed)."""

    def __init__(self):
        self.parts = []
        self.ino = 1

    def _entry(self, name, mode, data=b"", rdev=(0, 0)):
        self.ino += 1
        hdr = "070701" + "".join(
            f"{v:08X}" for v in (self.ino, mode, 0, 0, 1, 0, len(data), 0, 0, rdev[0], rdev[1], len(name) + 1, 0))
        blob = hdr.encode() + name.encode() + b"\0"
        blob += b"\0" * (-len(blob) % 4) + data + b"\0" * (-len(data) % 4)
        self.parts.append(blob)

    def dir(self, name):
        self._entry(name, 0o040755)

    def file(self, name, data, mode=0o100644):
        self._entry(name, mode, data)

    def chardev(self, name, major, minor):
        self._entry(name, 0o020600, rdev=(major, minor))

    def bytes(self):
        self._entry("TRAILER!!!", 0)
        out = b"".join(self.parts)
        return out + b"\0" * (-len(out) % 512)


def build_initramfs(kdir):
    moddir = kdir / "modules"
    order = module_closure(moddir)
    init = (HERE / "init.sh").read_bytes()
    if not BUSYBOX.is_file():
        die(f"{BUSYBOX} missing: install busybox-static (tools/apt-packages.txt)")
    key = hashlib.sha256(init + BUSYBOX.read_bytes() + "\n".join(map(str, order)).encode()).hexdigest()[:12]
    out = CACHE / f"initramfs-{kdir.name}-{key}.cpio"
    if out.is_file():
        return out
    c = Cpio()
    for d in ("bin", "dev", "proc", "sys", "newroot", "lib", "lib/modules"):
        c.dir(d)
    c.chardev("dev/console", 5, 1)
    c.file("bin/busybox", BUSYBOX.read_bytes(), 0o100755)
    c.file("init", init, 0o100755)
    names = []
    for path in order:
        name = pathlib.Path(path).name
        c.file(f"lib/modules/{name}", (moddir / path).read_bytes())
        names.append(name)
    c.file("lib/modules/load-order", ("\n".join(names) + "\n").encode())
    for old in CACHE.glob(f"initramfs-{kdir.name}-*.cpio"):
        old.unlink()
    tmp = out.with_suffix(".tmp")
    tmp.write_bytes(c.bytes())
    tmp.rename(out)
    return out


TSC_C = r"""
#include <stdio.h>
#include <time.h>
#include <x86intrin.h>
static double now(void) { struct timespec t; clock_gettime(CLOCK_MONOTONIC_RAW, &t); return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec; }
int main(void) {
  double t0 = now(); unsigned long long c0 = __rdtsc();
  while (now() - t0 < 0.2) {}
  double t1 = now(); unsigned long long c1 = __rdtsc();
  printf("%.0f\\n", (double)(c1 - c0) / (t1 - t0) / 1e3);
  return 0;
}
"""


def tsc_khz():
    """The host's TSC rate: under TCG the guest TSC is the host's. The guest's PIT
    calibration is racy under TCG (and a failed one hangs the boot), so run.sh
    passes it as tsc_early_khz. From the kernel log, else measured (cached)."""
    r = run(["dmesg"])
    m = re.findall(r"tsc: (?:Refined TSC clocksource calibration: |Detected )([0-9.]+) MHz", r.stdout)
    if m:
        return int(float(m[-1]) * 1000)
    exe = CACHE / "tsc-khz"
    if not exe.is_file():
        src = CACHE / "tsc-khz.c"
        src.write_text(TSC_C)
        r = run(["cc", "-O2", "-o", str(exe), str(src)])
        if r.returncode:
            die(f"cannot build the TSC rate probe: {r.stderr.strip()}")
    return int(float(run([str(exe)]).stdout))


def main():
    CACHE.mkdir(parents=True, exist_ok=True)
    with open(CACHE / ".lock", "w") as lock:  # parallel runs: one prepares, the others wait
        fcntl.flock(lock, fcntl.LOCK_EX)
        kdir = fetch_kernel()
        initrd = build_initramfs(kdir)
    print(f"KERNEL={kdir / 'vmlinux'}\nINITRD={initrd}\nVERSION={kdir.name}\nTSC_KHZ={tsc_khz()}")


if __name__ == "__main__":
    main()
