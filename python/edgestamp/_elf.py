"""What is wrong with a file that should be a shared library, before dlopen sees it.

A port of runtime/core/src/elf_check.cpp and the stat checks of shared_library.cpp, with the
same texts, so that the Python package refuses a file with the words the CLI uses. dlopen's own
message for most of these is generic ("invalid ELF header"), and for a FIFO it would block.
"""

import os
import stat
import struct
import sys

_ELFMAG = b"\x7fELF"
_EI_NIDENT = 16
_ELFCLASS32, _ELFCLASS64 = 1, 2
_ELFDATA2LSB, _ELFDATA2MSB = 1, 2
_ET_DYN = 3
_EM_NONE = 0
_PT_LOAD, _PT_DYNAMIC = 1, 2

_HOST_CLASS = _ELFCLASS64 if sys.maxsize > 2**32 else _ELFCLASS32
_HOST_ORDER = _ELFDATA2LSB if sys.byteorder == "little" else _ELFDATA2MSB
_ENDIAN = "<" if sys.byteorder == "little" else ">"
# Elf{32,64}_Ehdr after e_ident, and the program header, as struct formats.
if _HOST_CLASS == _ELFCLASS64:
    _EHDR = _ENDIAN + "HHIQQQIHHHHHH"
    _PHDR = _ENDIAN + "IIQQQQQQ"  # type, flags, offset, vaddr, paddr, filesz, memsz, align
else:
    _EHDR = _ENDIAN + "HHIIIIIHHHHHH"
    _PHDR = _ENDIAN + "IIIIIIII"  # type, offset, vaddr, paddr, filesz, memsz, flags, align
_EHDR_SIZE = _EI_NIDENT + struct.calcsize(_EHDR)
_PHDR_SIZE = struct.calcsize(_PHDR)


def _bytes(n):
    return f"{n} bytes"


def _host_machine():
    """e_machine of this interpreter's executable; EM_NONE if it cannot be read."""
    try:
        with open("/proc/self/exe", "rb") as f:
            header = f.read(_EHDR_SIZE)
        return struct.unpack_from(_ENDIAN + "H", header, _EI_NIDENT + 2)[0]
    except (OSError, struct.error):
        return _EM_NONE


def file_problem(path):
    """The stat checks of shared_library.cpp: the problem's text, or None."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        return "no such file"
    except NotADirectoryError:
        return "no such file"
    except OSError as e:
        return "cannot access: " + (e.strerror or str(e))
    if stat.S_ISDIR(info.st_mode):
        return "is a directory, not a shared library"
    problem = elf_shared_object_problem(path)
    return "not a loadable shared library: " + problem if problem else None


def elf_shared_object_problem(path):
    """elf_shared_object_problem() of elf_check.cpp: the problem's text, or None."""
    try:
        # Non-blocking: opening a FIFO for reading would otherwise wait for a writer.
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as e:
        return "cannot open: " + (e.strerror or str(e))
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            return "not a regular file (a FIFO, device or socket)"
        size = info.st_size
        ident = os.pread(fd, _EI_NIDENT, 0)
        if size < _EI_NIDENT or len(ident) < _EI_NIDENT or ident[:4] != _ELFMAG:
            return f"not an ELF file ({_bytes(size)})"
        if ident[4] != _HOST_CLASS:
            other = "32" if ident[4] == _ELFCLASS32 else "64"
            host = "32" if _HOST_CLASS == _ELFCLASS32 else "64"
            return f"an ELF file of another word size ({other}-bit), this host is {host}-bit"
        if ident[5] != _HOST_ORDER:
            return "an ELF file of the other byte order"
        raw = os.pread(fd, _EHDR_SIZE, 0)
        if size < _EHDR_SIZE or len(raw) < _EHDR_SIZE:
            return f"truncated: {_bytes(size)}, shorter than an ELF header"
        (e_type, e_machine, _version, _entry, e_phoff, _shoff, _flags, _ehsize, e_phentsize,
         e_phnum, _shentsize, _shnum, _shstrndx) = struct.unpack_from(_EHDR, raw, _EI_NIDENT)
        if e_type != _ET_DYN:
            return f"an ELF file but not a shared object (e_type {e_type})"
        machine = _host_machine()
        if machine != _EM_NONE and e_machine != machine:
            return (f"built for another machine (ELF e_machine {e_machine}, "
                    f"this host is {machine})")
        if e_phnum == 0 or e_phentsize != _PHDR_SIZE:
            return "an ELF shared object without valid program headers"
        headers_end = e_phoff + e_phnum * _PHDR_SIZE
        if headers_end > size:
            return (f"truncated: the program headers end at byte {headers_end}, "
                    f"the file has {_bytes(size)}")
        table = os.pread(fd, e_phnum * _PHDR_SIZE, e_phoff)
        if len(table) < e_phnum * _PHDR_SIZE:
            return "cannot read its program headers"
        for i in range(e_phnum):
            fields = struct.unpack_from(_PHDR, table, i * _PHDR_SIZE)
            if _HOST_CLASS == _ELFCLASS64:
                p_type, p_offset, p_filesz = fields[0], fields[2], fields[5]
            else:
                p_type, p_offset, p_filesz = fields[0], fields[1], fields[4]
            if p_type not in (_PT_LOAD, _PT_DYNAMIC):
                continue
            end = p_offset + p_filesz
            if end > size:
                return (f"truncated: a loadable segment ends at byte {end}, the file has "
                        f"{_bytes(size)} (an interrupted copy?)")
        return None
    except OSError as e:
        return "cannot open: " + (e.strerror or str(e))
    finally:
        os.close(fd)
