// A plugin file is checked before dlopen maps it: the dynamic loader mmaps every loadable
// segment the program headers describe, and touching a page past the end of a truncated file
// is SIGBUS, a crash of the host with no message. These checks read only the ELF header and
// the program headers, with plain reads.
#pragma once

#include <string>

namespace edgestamp {

// Empty when `path` is a regular file holding an ELF shared object of this host's class,
// byte order and machine whose program headers and loadable segments lie inside the file;
// otherwise what is wrong, in one line ("truncated: ...", "not an ELF file", ...).
std::string elf_shared_object_problem(const std::string& path);

}  // namespace edgestamp
