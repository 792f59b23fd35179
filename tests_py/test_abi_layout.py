"""graspd.h against _capi.py: the size and every field offset of every struct, compiled by
the C compiler from the header itself, and every #define'd or enum constant against its
Python counterpart. The struct and constant lists are parsed from the header, so a new
struct or constant without a Python twin fails here instead of being silently missed."""

import ctypes
import re
import shutil
import subprocess
from pathlib import Path

import pytest

import graspd
from graspd import _capi

HEADER = Path(__file__).resolve().parents[1] / "cpp" / "include" / "graspd" / "graspd.h"

#: header struct -> its ctypes declaration
STRUCTS = {
    "graspd_sdf_info": _capi.SdfInfo,
    "graspd_hand_options": _capi.HandOptions,
    "graspd_joint_info": _capi.JointInfo,
    "graspd_link_shape": _capi.LinkShapeC,
    "graspd_contact_params": _capi.ContactParamsC,
    "graspd_mass_properties": _capi.MassPropertiesC,
    "graspd_sim_params": _capi.SimParamsC,
    "graspd_hand_frame": _capi.HandFrameC,
    "graspd_energy_setup": _capi.EnergySetupC,
    "graspd_synth_options": _capi.SynthOptionsC,
    "graspd_approach_options": _capi.ApproachOptionsC,
}

NOT_CONSTANTS = {"GRASPD_API", "GRASPD_GRASPD_H"}


def _text():
    if not HEADER.exists():
        pytest.skip(f"no header at {HEADER} (tests run outside the source tree)")
    return re.sub(r"/\*.*?\*/", " ", HEADER.read_text(), flags=re.S)


def header_structs(text):
    """{struct name: [field names in order]} of every `typedef struct name { ... } name;`."""
    out = {}
    for name, body in re.findall(r"typedef\s+struct\s+(\w+)\s*\{(.*?)\}\s*\w+\s*;", text, flags=re.S):
        fields = []
        for decl in body.split(";"):
            decl = " ".join(decl.split())
            if not decl:
                continue
            parts = decl.split(",")
            first = re.match(r"^.*?[\s*](\w+)\s*(\[[^\]]*\])?$", parts[0])
            assert first, f"cannot parse field declaration {decl!r} of {name}"
            fields.append(first.group(1))
            for p in parts[1:]:
                m = re.match(r"^\s*\**\s*(\w+)\s*(\[[^\]]*\])?\s*$", p)
                assert m, f"cannot parse field declaration {decl!r} of {name}"
                fields.append(m.group(1))
        out[name] = fields
    return out


def header_constants(text):
    """Names of the object-like GRASPD_* macros with a value and of the enum members."""
    names = []
    for m in re.finditer(r"^\s*#\s*define\s+(GRASPD_\w+)(\(?)(.*)$", text, flags=re.M):
        if m.group(1) not in NOT_CONSTANTS and not m.group(2) and m.group(3).strip():
            names.append(m.group(1))
    for body in re.findall(r"typedef\s+enum\s+\w*\s*\{(.*?)\}", text, flags=re.S):
        names += re.findall(r"(GRASPD_\w+)\s*=", body)
    return list(dict.fromkeys(names))


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no C compiler (cc, gcc, clang) on PATH")
    text = _text()
    structs, constants = header_structs(text), header_constants(text)
    lines = ["#include <stddef.h>", "#include <stdio.h>", '#include "graspd/graspd.h"', "int main(void) {"]
    for s, fields in structs.items():
        lines.append(f'  printf("S {s} %zu\\n", sizeof(struct {s}));')
        for f in fields:
            lines.append(f'  printf("F {s} {f} %zu %zu\\n", offsetof(struct {s}, {f}), sizeof(((struct {s}*)0)->{f}));')
    for c in constants:
        lines.append(f'  printf("C {c} %lld\\n", (long long)({c}));')
    lines += ["  return 0;", "}"]
    d = tmp_path_factory.mktemp("abi_layout")
    (d / "layout.c").write_text("\n".join(lines) + "\n")
    subprocess.run([cc, "-std=c99", "-Wall", "-Werror", "-I", str(HEADER.parents[1]), str(d / "layout.c"), "-o",
                    str(d / "layout")], check=True, capture_output=True, text=True)
    out = subprocess.run([str(d / "layout")], check=True, capture_output=True, text=True).stdout
    sizes, fields, values = {}, {}, {}
    for line in out.splitlines():
        kind, *rest = line.split()
        if kind == "S":
            sizes[rest[0]] = int(rest[1])
        elif kind == "F":
            fields.setdefault(rest[0], []).append((rest[1], int(rest[2]), int(rest[3])))
        else:
            values[rest[0]] = int(rest[1])
    return structs, sizes, fields, values


def test_the_header_parser_finds_everything(compiled):
    structs, sizes, fields, values = compiled
    assert len(structs) >= 10 and "graspd_energy_setup" in structs and "graspd_link_shape" in structs
    assert structs["graspd_joint_info"][-2:] == ["lower", "upper"]  # `double lower, upper;`
    assert {"GRASPD_OK", "GRASPD_ERR_CANCELLED", "GRASPD_SHAPE_MESH", "GRASPD_NUM_TERMS"} <= set(values)


def test_every_struct_matches_its_ctypes_declaration(compiled):
    structs, sizes, fields, _ = compiled
    missing = sorted(set(structs) - set(STRUCTS))
    assert not missing, f"graspd.h structs without a ctypes twin in this test's STRUCTS map: {missing}"
    for name, cls in STRUCTS.items():
        assert name in structs, f"{name} is gone from graspd.h"
        assert ctypes.sizeof(cls) == sizes[name], f"sizeof({name}) {sizes[name]} != ctypes {ctypes.sizeof(cls)}"
        py = [f[0] for f in cls._fields_]
        assert py == structs[name], f"{name}: header fields {structs[name]} != ctypes fields {py}"
        for field, offset, size in fields[name]:
            d = getattr(cls, field)
            assert (d.offset, d.size) == (offset, size), \
                f"{name}.{field}: C offset {offset} size {size}, ctypes offset {d.offset} size {d.size}"


def test_every_constant_matches_python(compiled):
    values = compiled[3]
    lib = _capi.lib
    version = {k: v for k, v in values.items() if k.startswith("GRASPD_VERSION_")}
    unchecked = []
    for name, v in values.items():
        if name == "GRASPD_OK" or name.startswith("GRASPD_ERR_"):
            assert _capi.STATUS_NAMES.get(v) == name.replace("GRASPD_ERR_", "").replace("GRASPD_", ""), name
        elif name.startswith("GRASPD_GEOMETRY_"):
            assert _capi.GEOMETRY_VALUES[name[len("GRASPD_GEOMETRY_"):].lower()] == v, name
        elif name.startswith("GRASPD_JOINT_"):
            assert _capi.JOINT_TYPE_VALUES[name[len("GRASPD_JOINT_"):].lower()] == v, name
        elif name.startswith("GRASPD_SHAPE_"):
            assert _capi.SHAPE_TYPE_VALUES[name[len("GRASPD_SHAPE_"):].lower()] == v, name
        elif name.startswith("GRASPD_DOF_"):
            assert graspd.synth.DOF_ROLES[v] == name[len("GRASPD_DOF_"):].lower(), name
        elif name == "GRASPD_NUM_TERMS":
            assert len(graspd.TERMS) == v and lib.graspd_term_name(v) is None
        elif name.startswith("GRASPD_TERM_"):
            term = name[len("GRASPD_TERM_"):].lower()
            assert lib.graspd_term_name(v).decode() == term and list(graspd.TERMS)[v] == term, name
        elif name in version:
            continue
        else:
            unchecked.append(name)
    assert not unchecked, f"graspd.h constants without a Python counterpart checked here: {unchecked}"
    # Python's tables hold nothing the header lacks.
    assert set(_capi.STATUS_NAMES) == {v for k, v in values.items() if k == "GRASPD_OK" or k.startswith("GRASPD_ERR_")}
    for prefix, table in (("GRASPD_GEOMETRY_", _capi.GEOMETRY_VALUES), ("GRASPD_JOINT_", _capi.JOINT_TYPE_VALUES),
                          ("GRASPD_SHAPE_", _capi.SHAPE_TYPE_VALUES)):
        assert {prefix + k.upper() for k in table} == {k for k in values if k.startswith(prefix)}
    assert version["GRASPD_VERSION_NUMBER"] == _capi.ABI_VERSION == lib.graspd_version()
    assert lib.graspd_version_string().decode() == "{}.{}.{}".format(
        version["GRASPD_VERSION_MAJOR"], version["GRASPD_VERSION_MINOR"], version["GRASPD_VERSION_PATCH"])
