#!/usr/bin/env python3
"""The DDS IDL of ros2/edgestamp_msgs: what rosidl_generator_dds_idl makes of its msg/*.idl.

    dds_idl.py OUT.idl MSG_DIR
    dds_idl.py --check NATIVE.idl MSG_DIR

--check compares the converted types with edgestamp's own (idl/edgestamp_types.idl): every
struct of the same name, the same members in the same order, of the same type (char and octet
alike: one byte each on the wire), array size and sequence bound. Equal means the same XCDR1
bytes for the same values, so edgestamp's native serialization is the ROS 2 message's.

Each `module edgestamp_msgs { module msg { struct X { T f; ... } } }` becomes
`module edgestamp_msgs { module msg { module dds_ { struct X_ { T' f_; ... } } } }`, the
types ROS 2's rmw layers register (edgestamp_msgs::msg::dds_::X_), with the generator's
mapping (rosidl_generator_dds_idl/__init__.py: int8/uint8 -> octet, uint32 -> unsigned long,
..., nested messages -> pkg::msg::dds_::X_, arrays -> `T f_[N]`) and without the comments
(@verbatim), in one file, nested messages before their users (the #include order). Only the
subset of IDL that rosidl_adapter writes for .msg files is read; anything else is an error, so
that a message this cannot convert fails the build instead of testing something else.
"""
import pathlib
import re
import sys

IMPLICIT = {
    'int8': 'octet', 'uint8': 'octet', 'int16': 'short', 'uint16': 'unsigned short',
    'int32': 'long', 'uint32': 'unsigned long', 'int64': 'long long',
    'uint64': 'unsigned long long', 'boolean': 'boolean', 'octet': 'octet', 'float': 'float',
    'double': 'double',
}


def fail(path, line, what):
    sys.exit(f'dds_idl.py: {path}:{line}: {what}')


def without_comments(text):
    text = re.sub(r'//[^\n]*', '', text)
    # @verbatim (language="comment", text= "..." "\n" "...") spans lines; strings hold no ')'
    # that matters here except inside quotes, so skip quoted strings while matching.
    return re.sub(r'@verbatim\s*\((?:[^()"]|"(?:[^"\\]|\\.)*")*\)', '', text)


def dds_type(name, typedefs, path):
    if name in typedefs:
        return typedefs[name]
    if name in IMPLICIT:
        return IMPLICIT[name], None
    m = re.fullmatch(r'(\w+)::msg::(\w+)', name)
    if m:
        return f'{m.group(1)}::msg::dds_::{m.group(2)}_', None
    fail(path, 0, f"type '{name}' is not one rosidl_adapter writes for a .msg")


def convert(path):
    text = without_comments(path.read_text())
    includes = re.findall(r'#include\s+"([^"]+)"', text)
    text = re.sub(r'#include[^\n]*', '', text)
    m = re.fullmatch(r'\s*module\s+(\w+)\s*\{\s*module\s+msg\s*\{(.*)\}\s*;\s*\}\s*;\s*',
                     text, re.S)
    if not m:
        fail(path, 1, 'not `module <pkg> { module msg { ... }; };`')
    pkg, body = m.group(1), m.group(2)
    typedefs = {}
    for base, alias, size in re.findall(r'typedef\s+([\w:]+)\s+(\w+)\s*(?:\[(\d+)\])?\s*;', body):
        element, _ = dds_type(base, typedefs, path)
        typedefs[alias] = (element, size or None)
    body = re.sub(r'typedef[^;]*;', '', body)
    m = re.fullmatch(r'\s*struct\s+(\w+)\s*\{(.*)\}\s*;\s*', body, re.S)
    if not m:
        fail(path, 1, 'not one struct (constants modules are not supported)')
    name, members = m.group(1), m.group(2)
    lines = []
    for member in filter(None, (s.strip() for s in members.split(';'))):
        seq = re.fullmatch(r'sequence<\s*([\w:]+)\s*(?:,\s*(\d+))?\s*>\s+(\w+)', member)
        plain = re.fullmatch(r'([\w:]+)\s+(\w+)', member)
        if seq:
            element, size = dds_type(seq.group(1), typedefs, path)
            if size:
                fail(path, 0, f"{member}: a sequence of arrays")
            bound = f', {seq.group(2)}' if seq.group(2) else ''
            lines.append(f'sequence<{element}{bound}> {seq.group(3)}_;')
        elif plain:
            element, size = dds_type(plain.group(1), typedefs, path)
            lines.append(f'{element} {plain.group(2)}_' + (f'[{size}]' if size else '') + ';')
        else:
            fail(path, 0, f"member '{member}' is not `TYPE NAME`")
    struct = (f'module {pkg} {{\nmodule msg {{\nmodule dds_ {{\nstruct {name}_ {{\n' +
              '\n'.join(lines) + '\n};\n};  // module dds_\n};  // module msg\n};  // module ' +
              pkg + '\n')
    return includes, struct


def members_of(idl):
    """{struct: [(type, name, array size, sequence bound)]} of an IDL text (the subset above)."""
    text = re.sub(r'//[^\n]*', '', idl)
    text = re.sub(r'@\w+(\s*\([^)]*\))?', '', text)  # @key, @final
    structs = {}
    for name, body in re.findall(r'struct\s+(\w+)\s*\{([^}]*)\}', text):
        fields = []
        for member in filter(None, (m.strip() for m in body.split(';'))):
            member = re.sub(r'\s+', ' ', member)
            seq = re.fullmatch(r'sequence<\s*([\w:]+)\s*,\s*(\d+)\s*> (\w+)', member)
            arr = re.fullmatch(r'([\w: ]+?) (\w+)(?:\[(\d+)\])?', member)
            if seq:
                fields.append((seq.group(1), seq.group(3), None, seq.group(2)))
            elif arr:
                fields.append((arr.group(1), arr.group(2), arr.group(3), None))
            else:
                sys.exit(f'dds_idl.py: struct {name}: cannot read member {member!r}')
        structs[name] = fields
    return structs


def normalized(structs, ros):
    out = {}
    for name, fields in structs.items():
        key = name[:-1] if ros else name
        rows = []
        for type_, field, size, bound in fields:
            type_ = type_.split('::')[-1]
            if ros:
                type_ = type_[:-1] if type_.endswith('_') else type_
                field = field[:-1]
            rows.append(('octet' if type_ == 'char' else type_, field, size, bound))
        out[key] = rows
    return out


def check(native_path, ros_text):
    native = normalized(members_of(pathlib.Path(native_path).read_text()), ros=False)
    ros = normalized(members_of(ros_text), ros=True)
    problems = []
    for name in sorted(set(native) | set(ros)):
        if name not in ros:
            problems.append(f'{name}: in {native_path}, no ros2/edgestamp_msgs message')
        elif name not in native:
            problems.append(f'{name}: a ros2/edgestamp_msgs message not in {native_path}')
        elif native[name] != ros[name]:
            for i in range(max(len(native[name]), len(ros[name]))):
                a = native[name][i] if i < len(native[name]) else None
                b = ros[name][i] if i < len(ros[name]) else None
                if a != b:
                    problems.append(f'{name}: member {i}: native {a}, ROS 2 {b}')
                    break
    for problem in problems:
        print(f'dds_idl.py: {problem}', file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f'{len(native)} structs: members, types, array sizes and sequence bounds equal')


def main():
    if len(sys.argv) == 4 and sys.argv[1] == '--check':
        native, msg_dir = sys.argv[2], pathlib.Path(sys.argv[3])
    elif len(sys.argv) == 3:
        native, msg_dir = None, pathlib.Path(sys.argv[2])
    else:
        sys.exit('usage: dds_idl.py OUT.idl MSG_DIR | --check NATIVE.idl MSG_DIR')
    converted = {p.stem: convert(p) for p in sorted(msg_dir.glob('*.idl'))}
    if not converted:
        sys.exit(f'dds_idl.py: {msg_dir}: no .idl files')
    done, order = set(), []

    def visit(stem, path=()):
        if stem in done:
            return
        if stem in path:
            sys.exit(f'dds_idl.py: include cycle through {stem}')
        for include in converted[stem][0]:
            visit(pathlib.Path(include).stem, path + (stem,))
        done.add(stem)
        order.append(stem)

    for stem in converted:
        visit(stem)
    text = ('// Generated by tests/ros2/dds_idl.py from ros2/edgestamp_msgs/msg/*.idl: the DDS\n'
            '// types ROS 2 registers for them (rosidl_generator_dds_idl). Do not edit.\n\n' +
            '\n'.join(converted[s][1] for s in order))
    if native:
        check(native, text)
    else:
        pathlib.Path(sys.argv[1]).write_text(text)


if __name__ == '__main__':
    main()
