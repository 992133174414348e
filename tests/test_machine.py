"""curgen.run.machine: what the manifest records about the CPU and the numeric libraries."""

from __future__ import annotations

import json

import torch

from curgen.run.machine import ISA_FLAGS, _library_versions, machine_info, parse_cpuinfo

CPUINFO = """processor	: 0
vendor_id	: AuthenticAMD
cpu family	: 25
model		: 1
model name	: AMD EPYC 7763 64-Core Processor
stepping	: 1
flags		: fpu sse4_2 avx fma avx2 sha_ni

processor	: 1
vendor_id	: GenuineIntel
model name	: another block, never read
flags		: avx512f
"""


def test_parse_cpuinfo_reads_the_first_processor():
    assert parse_cpuinfo(CPUINFO) == {
        "cpu_model": "AMD EPYC 7763 64-Core Processor", "cpu_vendor": "AuthenticAMD", "cpu_family": "25",
        "cpu_model_number": "1", "cpu_stepping": "1", "isa_flags": ["sse4_2", "avx", "avx2", "fma"]}


def test_parse_cpuinfo_without_the_fields():
    assert parse_cpuinfo("") == {}
    assert parse_cpuinfo("processor\t: 0\nFeatures\t: fp asimd\n") == {"isa_flags": []}  # ARM: no x86 flag


def test_library_versions_from_torch_config():
    text = ("  - Intel(R) oneAPI Math Kernel Library Version 2024.2-Product Build 20240605 for Intel(R) 64\n"
            "  - Intel(R) MKL-DNN v3.12.0 (Git Hash 80afa71049cd)\n")
    assert _library_versions(text) == {"mkl": "2024.2", "onednn": "v3.12.0"}
    assert _library_versions("  - CPU capability usage: AVX2\n") == {}


def test_machine_info_describes_this_machine(monkeypatch):
    monkeypatch.setenv("MKL_CBWR", "COMPATIBLE")
    monkeypatch.delenv("ATEN_CPU_CAPABILITY", raising=False)
    info = machine_info()
    assert json.loads(json.dumps(info)) == info
    assert info["torch"] == torch.__version__
    assert info["torch_cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert info["torch_threads"] == torch.get_num_threads()
    assert isinstance(info["cpu_model"], str) and info["cpu_model"]
    assert isinstance(info["llvm_cpu"], str) and info["llvm_cpu"]
    assert info["numeric_env"] == {"MKL_CBWR": "COMPATIBLE"}
    assert set(info.get("isa_flags", [])) <= set(ISA_FLAGS)
