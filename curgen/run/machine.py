"""What a run's numbers depend on besides the code and the seeds: the CPU and the numeric libraries.

The student (numba) and everything but the teacher are reproducible bit for bit across x86-64 CPUs. The
teacher's network is not: torch picks its CPU kernels by the instruction set it finds (its "CPU capability")
and MKL picks its own, and the rounding differs between them (paper.md, "What is reproducible where"). So
the manifest records, beside the package versions, what `machine_info` returns.
"""

from __future__ import annotations

import os
import platform
import re
from pathlib import Path

ISA_FLAGS = ("sse4_2", "avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_vnni", "avx512_bf16",
             "avx512_fp16", "amx_bf16", "amx_tile")
"""The /proc/cpuinfo flags that decide which kernels torch, MKL, oneDNN and LLVM choose."""
NUMERIC_ENV = ("ATEN_CPU_CAPABILITY", "MKL_CBWR", "MKL_ENABLE_INSTRUCTIONS", "ONEDNN_MAX_CPU_ISA",
               "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES")
"""Environment variables that change those choices, recorded when set."""


def parse_cpuinfo(text: str) -> dict:
    """The first processor's model, vendor, family, model number, stepping and ISA flags (those of
    ISA_FLAGS it has, in that order) from the text of /proc/cpuinfo; keys absent from the text are left out."""
    fields: dict[str, str] = {}
    for line in text.splitlines():
        if not line.strip():
            if fields:
                break  # the end of the first processor's block
            continue
        key, _, value = line.partition(":")
        fields.setdefault(key.strip(), value.strip())
    info: dict = {}
    for key, name in (("model name", "cpu_model"), ("vendor_id", "cpu_vendor"), ("cpu family", "cpu_family"),
                      ("model", "cpu_model_number"), ("stepping", "cpu_stepping")):
        if key in fields:
            info[name] = fields[key]
    flags = set(fields.get("flags", fields.get("Features", "")).split())
    if flags:
        info["isa_flags"] = [f for f in ISA_FLAGS if f in flags]
    return info


def _library_versions(config: str) -> dict:
    """MKL's and oneDNN's versions from the text of ``torch.__config__.show()``."""
    versions = {}
    mkl = re.search(r"Math Kernel Library Version ([\d.]+)", config)
    if mkl:
        versions["mkl"] = mkl.group(1)
    onednn = re.search(r"(?:MKL-DNN|oneDNN) (v\S+)", config)
    if onednn:
        versions["onednn"] = onednn.group(1)
    return versions


def machine_info(torch_facts: bool = True) -> dict:
    """A JSON-ready description of this machine's CPU and numeric libraries; without ``torch_facts`` (a run
    none of whose experiments uses torch) the torch keys are left out and torch is not imported, which costs
    seconds.

    Keys: ``cpu_model`` (/proc/cpuinfo's model name, else `platform.processor()`), and where /proc/cpuinfo
    says so ``cpu_vendor``, ``cpu_family``, ``cpu_model_number``, ``cpu_stepping``, ``isa_flags``;
    ``machine`` (e.g. 'x86_64'), ``os``; ``torch`` (version), ``torch_cpu_capability`` (the kernel set torch
    dispatches to, e.g. 'AVX512'), ``torch_threads``, ``mkl`` and ``onednn`` (versions, when torch was built
    with them); ``llvm_cpu`` (the CPU numba compiles the student's kernel for); ``numeric_env`` (those of
    NUMERIC_ENV that are set).
    """
    import llvmlite.binding as llvm

    cpuinfo = Path("/proc/cpuinfo")
    info = parse_cpuinfo(cpuinfo.read_text()) if cpuinfo.is_file() else {}
    info.setdefault("cpu_model", platform.processor() or platform.machine())
    info.update(machine=platform.machine(), os=platform.platform())
    if torch_facts:
        import torch

        info.update(torch=torch.__version__, torch_cpu_capability=torch.backends.cpu.get_cpu_capability(),
                    torch_threads=torch.get_num_threads())
        info.update(_library_versions(torch.__config__.show()))
    info["llvm_cpu"] = llvm.get_host_cpu_name()
    info["numeric_env"] = {name: os.environ[name] for name in NUMERIC_ENV if name in os.environ}
    return info
