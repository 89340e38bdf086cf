/// ELF loader: a real firmware image loads; damaged copies fail with an error naming the file
/// and the field.

#include "models/cpu/elf_image.h"

#include <gtest/gtest.h>

#include <cstring>
#include <elf.h>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

namespace {

const std::string ELF_PATH = std::string(GRUG_BINARY_DIR) + "/firmware/tests/test_rv32im.elf";

std::vector<uint8_t> read_elf() {
  std::ifstream in(ELF_PATH, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string load_error(const std::vector<uint8_t>& bytes) {
  try {
    cpu::ElfImage::load_memory(bytes, "damaged.elf");
  } catch (const cpu::ElfError& e) {
    return e.what();
  }
  return "";
}

Elf32_Ehdr* header(std::vector<uint8_t>& b) {
  return reinterpret_cast<Elf32_Ehdr*>(b.data());
}

TEST(ElfImage, LoadsFirmwareWithSymbols) {
  const cpu::ElfImage img = cpu::ElfImage::load_file(ELF_PATH);
  EXPECT_EQ(img.entry(), 0x80000000u);
  ASSERT_FALSE(img.segments().empty());
  EXPECT_EQ(img.segments()[0].addr, 0x80000000u);
  const auto main_addr = img.symbol_address("main");
  ASSERT_TRUE(main_addr.has_value());
  EXPECT_EQ(img.symbolize(*main_addr), "main");
  EXPECT_EQ(img.symbolize(*main_addr + 0x1c), "main+0x1c");
  EXPECT_TRUE(img.symbol_address("tohost").has_value());
  EXPECT_NO_THROW(img.check_fits({{0x80000000u, 16u << 20}}));
}

TEST(ElfImage, SegmentOutsideMemory) {
  const cpu::ElfImage img = cpu::ElfImage::load_file(ELF_PATH);
  try {
    img.check_fits({{0x90000000u, 1u << 20}});
    FAIL() << "no error";
  } catch (const cpu::ElfError& e) {
    EXPECT_NE(std::string(e.what()).find("test_rv32im.elf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("outside memory"), std::string::npos) << e.what();
  }
}

TEST(ElfImage, MissingFile) {
  try {
    cpu::ElfImage::load_file("/nonexistent/dir/none.elf");
    FAIL() << "no error";
  } catch (const cpu::ElfError& e) {
    EXPECT_NE(std::string(e.what()).find("none.elf: cannot open"), std::string::npos) << e.what();
  }
}

TEST(ElfImage, RejectsDamagedFiles) {
  const std::vector<uint8_t> good = read_elf();
  ASSERT_GT(good.size(), 1000u);

  auto b = good;
  b.resize(20);
  EXPECT_NE(load_error(b).find("truncated"), std::string::npos) << load_error(b);

  b = good;
  b.resize(header(b)->e_phoff + 8);
  EXPECT_NE(load_error(b).find("e_phoff"), std::string::npos) << load_error(b);

  b = good;
  b[1] = 'X';
  EXPECT_NE(load_error(b).find("magic"), std::string::npos) << load_error(b);

  b = good;
  b[EI_CLASS] = ELFCLASS64;
  EXPECT_NE(load_error(b).find("ELFCLASS64"), std::string::npos) << load_error(b);

  b = good;
  b[EI_DATA] = ELFDATA2MSB;
  EXPECT_NE(load_error(b).find("EI_DATA"), std::string::npos) << load_error(b);

  b = good;
  header(b)->e_machine = EM_X86_64;
  EXPECT_NE(load_error(b).find("e_machine is 62"), std::string::npos) << load_error(b);

  b = good;
  header(b)->e_type = ET_DYN;
  EXPECT_NE(load_error(b).find("e_type"), std::string::npos) << load_error(b);

  b = good;
  header(b)->e_phentsize = 7;
  EXPECT_NE(load_error(b).find("e_phentsize"), std::string::npos) << load_error(b);

  b = good;
  header(b)->e_phoff = 0xfffffff0u;
  EXPECT_NE(load_error(b).find("e_phoff"), std::string::npos) << load_error(b);

  // A segment whose file bytes run past the end of the file.
  b = good;
  auto* ph = reinterpret_cast<Elf32_Phdr*>(b.data() + header(b)->e_phoff);
  for (unsigned i = 0; i < header(b)->e_phnum; ++i)
    if (ph[i].p_type == PT_LOAD) {
      ph[i].p_filesz = static_cast<uint32_t>(b.size());
      ph[i].p_memsz = ph[i].p_filesz;
      break;
    }
  EXPECT_NE(load_error(b).find("p_filesz"), std::string::npos) << load_error(b);

  b = good;
  ph = reinterpret_cast<Elf32_Phdr*>(b.data() + header(b)->e_phoff);
  for (unsigned i = 0; i < header(b)->e_phnum; ++i)
    if (ph[i].p_type == PT_LOAD) {
      ph[i].p_memsz = 0;
      ph[i].p_filesz = 16;
      break;
    }
  // Every load segment of this image but one is fine; the damaged one is skipped or rejected.
  const std::string err = load_error(b);
  EXPECT_TRUE(err.empty() || err.find("damaged.elf") == 0) << err;

  // Every error names the file.
  b = good;
  header(b)->e_machine = 0;
  EXPECT_EQ(load_error(b).rfind("damaged.elf: ", 0), 0u);
}

// A file cut inside (or before) its section header table, or with a garbage e_shoff, e_shnum,
// e_shentsize, e_shstrndx, e_phoff or e_phnum, is an error naming the file and the field: the
// loader must not drop the symbols (and tohost with them) and carry on.
TEST(ElfImage, RejectsDamagedSectionHeaders) {
  const std::vector<uint8_t> good = read_elf();
  ASSERT_GT(good.size(), 1000u);
  const uint32_t shoff = header(const_cast<std::vector<uint8_t>&>(good))->e_shoff;
  const uint32_t shnum = header(const_cast<std::vector<uint8_t>&>(good))->e_shnum;
  ASSERT_GT(shoff, 0u);
  ASSERT_GT(shnum, 2u);
  ASSERT_EQ(uint64_t{shoff} + shnum * sizeof(Elf32_Shdr), good.size()); // the table ends the file
  const auto expect_error = [](const std::vector<uint8_t>& b, const std::string& what) {
    const std::string err = load_error(b);
    EXPECT_EQ(err.rfind("damaged.elf: ", 0), 0u) << err;
    EXPECT_NE(err.find(what), std::string::npos) << err;
  };

  for (const size_t cut : {good.size() - 1, good.size() - sizeof(Elf32_Shdr) - 3,
                           size_t{shoff} + sizeof(Elf32_Shdr) + 1, size_t{shoff}}) {
    auto b = good;
    b.resize(cut);
    SCOPED_TRACE(cut);
    expect_error(b, "section headers of 40 bytes run past the end of the file");
    expect_error(b, "truncated");
  }
  // Cut before the table's start: the sections themselves run past the end too.
  auto b = good;
  b.resize(shoff - 16);
  expect_error(b, "e_shoff 0x");

  b = good;
  header(b)->e_shoff = 0xfffffff0u;
  expect_error(b, "e_shoff 0xfffffff0 + ");
  b = good;
  header(b)->e_shoff = 8;
  expect_error(b, "e_shoff 0x8 points into the ELF header");
  b = good;
  header(b)->e_shoff = 0;
  expect_error(b, "e_shoff is 0");
  b = good;
  header(b)->e_shnum = 0xfff0;
  expect_error(b, "65520 section headers");
  b = good;
  header(b)->e_shentsize = 32;
  expect_error(b, "e_shentsize is 32, expected 40");
  b = good;
  header(b)->e_shstrndx = static_cast<uint16_t>(shnum + 5);
  expect_error(b, "e_shstrndx");
  b = good;
  header(b)->e_phnum = 0xfff0;
  expect_error(b, "program headers run past the end of the file");
  b = good;
  header(b)->e_phoff = 4;
  expect_error(b, "e_phoff 0x4 points into the ELF header");

  // A symbol table whose bytes (or string table link) are not in the file.
  const auto symtab = [&](std::vector<uint8_t>& bytes) -> Elf32_Shdr* {
    auto* sh = reinterpret_cast<Elf32_Shdr*>(bytes.data() + shoff);
    for (uint32_t i = 0; i < shnum; ++i)
      if (sh[i].sh_type == SHT_SYMTAB)
        return &sh[i];
    return nullptr;
  };
  b = good;
  ASSERT_NE(symtab(b), nullptr);
  symtab(b)->sh_offset = static_cast<uint32_t>(good.size()) - 8;
  expect_error(b, "sh_offset");
  b = good;
  symtab(b)->sh_link = shnum + 1;
  expect_error(b, "is not a string table");
  b = good;
  symtab(b)->sh_entsize = 3;
  expect_error(b, "sh_entsize is 3");

  // A stripped file (no section header table at all) still loads.
  b = good;
  header(b)->e_shoff = 0;
  header(b)->e_shnum = 0;
  header(b)->e_shstrndx = 0;
  b.resize(shoff);
  EXPECT_EQ(load_error(b), "");
}

TEST(ElfImage, RandomCorruptionNeverCrashes) {
  // Fixed seed: flip bytes in the headers and tables, truncate at random; every outcome is a
  // loaded image or an ElfError naming the file.
  const std::vector<uint8_t> good = read_elf();
  std::mt19937 rng(1234);
  unsigned rejected = 0;
  for (int iter = 0; iter < 400; ++iter) {
    auto b = good;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int f = 0; f < flips; ++f) {
      // Half the flips hit the ELF and program headers, half anywhere (section tables).
      const size_t pos = (rng() & 1) ? rng() % 256 : rng() % b.size();
      b[pos] = static_cast<uint8_t>(rng());
    }
    if (rng() % 4 == 0)
      b.resize(rng() % b.size());
    const std::string err = load_error(b);
    if (!err.empty()) {
      ++rejected;
      EXPECT_EQ(err.rfind("damaged.elf: ", 0), 0u) << err;
    }
  }
  EXPECT_GT(rejected, 50u);
}

} // namespace
