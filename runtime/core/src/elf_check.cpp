#include "elf_check.hpp"

#include <elf.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <vector>

#include "edgestamp/core/file_access.hpp"

namespace edgestamp {
namespace {

#if UINTPTR_MAX == 0xffffffffffffffffu
using ElfHeader = Elf64_Ehdr;
using ProgramHeader = Elf64_Phdr;
constexpr unsigned char kHostClass = ELFCLASS64;
#else
using ElfHeader = Elf32_Ehdr;
using ProgramHeader = Elf32_Phdr;
constexpr unsigned char kHostClass = ELFCLASS32;
#endif

#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
constexpr unsigned char kHostByteOrder = ELFDATA2LSB;
#else
constexpr unsigned char kHostByteOrder = ELFDATA2MSB;
#endif

// Reads exactly `size` bytes at `offset`; false on a short read or an error.
bool read_at(int fd, void* out, std::size_t size, std::uint64_t offset) {
  auto* bytes = static_cast<char*>(out);
  while (size > 0) {
    const ssize_t n = ::pread(fd, bytes, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    bytes += n;
    size -= static_cast<std::size_t>(n);
    offset += static_cast<std::uint64_t>(n);
  }
  return true;
}

// The machine this host runs as, from its own executable: a plugin for another CPU would
// only fail inside dlopen with a less direct message.
std::uint16_t host_machine() {
  static const std::uint16_t machine = [] {
    ElfHeader self{};
    const FileDescriptor fd(::open("/proc/self/exe", O_RDONLY | O_CLOEXEC));
    if (fd.get() < 0 || !read_at(fd.get(), &self, sizeof self, 0)) return std::uint16_t{EM_NONE};
    return static_cast<std::uint16_t>(self.e_machine);
  }();
  return machine;
}

std::string bytes(std::uint64_t n) { return std::to_string(n) + " bytes"; }

}  // namespace

std::string elf_shared_object_problem(const std::string& path) {
  // Non-blocking: opening a FIFO for reading would otherwise wait for a writer for ever.
  const OpenedFile file = open_for_reading(path);
  if (file.error != 0) return "cannot open: " + error_text(file.error);
  if (!file.regular()) return "not a regular file (a FIFO, device or socket)";
  const FileDescriptor& fd = file.fd;
  const std::uint64_t file_size = file.size();

  ElfHeader header{};
  if (file_size < EI_NIDENT || !read_at(fd.get(), &header, EI_NIDENT, 0) ||
      std::memcmp(header.e_ident, ELFMAG, SELFMAG) != 0) {
    return "not an ELF file (" + bytes(file_size) + ")";
  }
  if (header.e_ident[EI_CLASS] != kHostClass) {
    return std::string("an ELF file of another word size (") +
           (header.e_ident[EI_CLASS] == ELFCLASS32 ? "32" : "64") + "-bit), this host is " +
           (kHostClass == ELFCLASS32 ? "32" : "64") + "-bit";
  }
  if (header.e_ident[EI_DATA] != kHostByteOrder) {
    return "an ELF file of the other byte order";
  }
  if (file_size < sizeof header || !read_at(fd.get(), &header, sizeof header, 0)) {
    return "truncated: " + bytes(file_size) + ", shorter than an ELF header";
  }
  if (header.e_type != ET_DYN)
    return "an ELF file but not a shared object (e_type " + std::to_string(header.e_type) + ")";
  if (const std::uint16_t machine = host_machine();
      machine != EM_NONE && header.e_machine != machine) {
    return "built for another machine (ELF e_machine " + std::to_string(header.e_machine) +
           ", this host is " + std::to_string(machine) + ")";
  }
  if (header.e_phnum == 0 || header.e_phentsize != sizeof(ProgramHeader)) {
    return "an ELF shared object without valid program headers";
  }
  const std::uint64_t headers_end =
      std::uint64_t{header.e_phoff} + std::uint64_t{header.e_phnum} * sizeof(ProgramHeader);
  if (headers_end > file_size) {
    return "truncated: the program headers end at byte " + std::to_string(headers_end) +
           ", the file has " + bytes(file_size);
  }
  std::vector<ProgramHeader> segments(header.e_phnum);
  if (!read_at(fd.get(), segments.data(), segments.size() * sizeof(ProgramHeader),
               header.e_phoff)) {
    return "cannot read its program headers";
  }
  for (const ProgramHeader& segment : segments) {
    if (segment.p_type != PT_LOAD && segment.p_type != PT_DYNAMIC) continue;
    const std::uint64_t end = std::uint64_t{segment.p_offset} + segment.p_filesz;
    if (end < segment.p_offset || end > file_size) {
      return "truncated: a loadable segment ends at byte " + std::to_string(end) +
             ", the file has " + bytes(file_size) + " (an interrupted copy?)";
    }
  }
  return {};
}

}  // namespace edgestamp
