// NumPy .npy I/O: files written byte by byte for every dtype, order, byte order and version;
// exact round trips; every malformed header and truncated data section refused with an
// InputError naming the file; random bytes never crash; and, where numpy is installed, files
// numpy wrote read back and files we wrote read by numpy.
#include "stabilis/model/npy.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "stabilis/model/error.hpp"
#include "stabilis/model/matrix_file.hpp"
#include "stabilis/model/matrix_market.hpp"

namespace stabilis::model {
namespace {

using Eigen::MatrixXd;

// A .npy file: magic, version major.0, header length (2 bytes for 1.0, 4 otherwise), the header
// padded with blanks and '\n' to a multiple of 64 bytes when `pad`, then `data`.
std::string NpyFile(int major, std::string header, const std::string& data, bool pad = true) {
  const std::size_t prefix = major == 1 ? 10 : 12;
  if (pad) {
    header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
    header += '\n';
  }
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  for (std::size_t k = 0; k < prefix - 8; ++k)
    out += static_cast<char>((header.size() >> (8 * k)) & 0xff);
  return out + header + data;
}

std::string Header(const std::string& descr, bool fortran, const std::string& shape) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") +
         ", 'shape': " + shape + ", }";
}

// The bytes of `bits` (its low `size` bytes) in the given byte order.
std::string Bytes(std::uint64_t bits, int size, bool big_endian) {
  std::string out(static_cast<std::size_t>(size), '\0');
  for (int k = 0; k < size; ++k)
    out[static_cast<std::size_t>(big_endian ? size - 1 - k : k)] =
        static_cast<char>(bits >> (8 * k));
  return out;
}

// The raw bits of `value` stored as dtype kind/size.
std::uint64_t Bits(double value, char kind, int size) {
  if (kind == 'f')
    return size == 8 ? std::bit_cast<std::uint64_t>(value)
                     : std::bit_cast<std::uint32_t>(static_cast<float>(value));
  return static_cast<std::uint64_t>(
      static_cast<std::int64_t>(value));  // two's complement, truncated by Bytes
}

void ExpectNpyError(const std::string& bytes, const std::string& fragment) {
  try {
    const MatrixXd M = ParseNpy(bytes, "m.npy");
    ADD_FAILURE() << "no InputError (expected '" << fragment << "'), parsed " << M.rows() << "x"
                  << M.cols();
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "m.npy");
    EXPECT_EQ(e.where().line, 0);
    EXPECT_NE(e.message().find(fragment), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("m.npy: error: ", 0), 0u) << e.what();
  }
}

std::filesystem::path NpyTempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("stabilis_npy_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Npy, FormatParseRoundTripsDoublesExactly) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd M(5, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i) M(i, j) = u(rng) * std::pow(10.0, (i * 53 + j * 17) % 600 - 300);
  M(0, 0) = -0.0;
  M(1, 0) = std::numeric_limits<double>::denorm_min();
  M(2, 0) = std::numeric_limits<double>::max();
  const std::string bytes = FormatNpy(M);
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header_length =
      static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  EXPECT_EQ((10 + header_length) % 64, 0u);  // data aligned as numpy.save aligns it
  EXPECT_EQ(bytes[10 + header_length - 1], '\n');
  EXPECT_NE(bytes.find("'descr': '<f8', 'fortran_order': False, 'shape': (5, 3)"),
            std::string::npos);
  EXPECT_EQ(bytes.size(), 10 + header_length + 8 * 15);
  const MatrixXd back = ParseNpy(bytes, "m.npy");
  ASSERT_EQ(back.rows(), 5);
  ASSERT_EQ(back.cols(), 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 5; ++i)
      EXPECT_EQ(std::bit_cast<std::uint64_t>(back(i, j)), std::bit_cast<std::uint64_t>(M(i, j)));
  EXPECT_THROW(FormatNpy(MatrixXd::Constant(1, 1, std::nan(""))), PreconditionError);
}

// Every dtype in both byte orders, C and Fortran order, versions 1.0, 2.0 and 3.0.
TEST(Npy, ReadsEveryDtypeOrderAndVersionWrittenByHand) {
  MatrixXd signed_values(2, 3), unsigned_values(2, 3), bools(2, 3);
  signed_values << 1, -2, 3.5, -4, 0, 127;
  unsigned_values << 1, 2, 3, 4, 0, 255;
  bools << 1, 0, 0, 1, 1, 0;
  struct Type {
    char kind;
    int size;
  };
  const std::vector<Type> types = {{'f', 8}, {'f', 4}, {'i', 8}, {'i', 4}, {'i', 2}, {'i', 1},
                                   {'u', 8}, {'u', 4}, {'u', 2}, {'u', 1}, {'b', 1}};
  int files = 0;
  for (const Type& type : types) {
    MatrixXd expected = type.kind == 'f'   ? signed_values
                        : type.kind == 'b' ? bools
                                           : unsigned_values;
    if (type.kind == 'i') {
      expected = signed_values;
      expected(0, 2) = 3;  // integers: no 3.5
    }
    for (const char order : std::string(type.size == 1 ? "<>|" : "<>")) {
      const bool big = order == '>';
      for (const bool fortran : {false, true}) {
        std::string data;
        for (int outer = 0; outer < (fortran ? 3 : 2); ++outer)
          for (int inner = 0; inner < (fortran ? 2 : 3); ++inner) {
            const double v = fortran ? expected(inner, outer) : expected(outer, inner);
            data += Bytes(Bits(v, type.kind, type.size), type.size, big);
          }
        const std::string descr = std::string(1, order) + type.kind + std::to_string(type.size);
        for (const int major : {1, 2, 3}) {
          const std::string file = NpyFile(major, Header(descr, fortran, "(2, 3)"), data);
          SCOPED_TRACE(descr + (fortran ? " F " : " C ") + std::to_string(major) + ".0");
          const MatrixXd M = ParseNpy(file, "m.npy");
          ASSERT_EQ(M.rows(), 2);
          ASSERT_EQ(M.cols(), 3);
          EXPECT_EQ(M, expected);
          ++files;
        }
      }
    }
  }
  EXPECT_EQ(files, (8 * 2 + 3 * 3) * 2 * 3);
}

TEST(Npy, BigEndianDoublesAndExtremeIntegers) {
  const double x = -1.0 / 3.0;
  std::string data = Bytes(std::bit_cast<std::uint64_t>(x), 8, true);
  EXPECT_EQ(static_cast<unsigned char>(data[0]), 0xbf);  // sign and exponent first
  EXPECT_EQ(ParseNpy(NpyFile(1, Header(">f8", false, "(1, 1)"), data))(0, 0), x);
  const std::string i8 =
      Bytes(static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::min()), 8, true) +
      Bytes(static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()), 8, true);
  const MatrixXd M = ParseNpy(NpyFile(1, Header(">i8", false, "(2,)"), i8));
  EXPECT_EQ(M(0, 0), -0x1p63);
  EXPECT_EQ(M(1, 0), 0x1p63);  // 2^63 − 1 rounds to the nearest double
  EXPECT_EQ(ParseNpy(NpyFile(1, Header("<u8", false, "(1,)"), std::string(8, '\xff')))(0, 0),
            0x1p64);
  EXPECT_EQ(ParseNpy(NpyFile(1, Header("|i1", false, "(1,)"), "\x80"))(0, 0), -128);
}

TEST(Npy, OneDimensionalIsAColumnAndEmptyShapesAreMatrices) {
  std::string data;
  for (const double v : {1.0, 2.0, 3.0}) data += Bytes(std::bit_cast<std::uint64_t>(v), 8, false);
  const MatrixXd column = ParseNpy(NpyFile(1, Header("<f8", false, "(3,)"), data));
  ASSERT_EQ(column.rows(), 3);
  ASSERT_EQ(column.cols(), 1);
  EXPECT_EQ(column(2, 0), 3.0);
  // Header variants numpy writes or accepts: double quotes, no trailing comma, keys in any
  // order, Python 2 long literals, no padding and no '\n'.
  const std::string variant = "{\"shape\": (3L, 1L), \"fortran_order\": True, \"descr\": \"<f8\"}";
  EXPECT_EQ(ParseNpy(NpyFile(1, variant, data, false)), column);
  const MatrixXd empty = ParseNpy(NpyFile(1, Header("<f8", false, "(0, 4)"), ""));
  EXPECT_EQ(empty.rows(), 0);
  EXPECT_EQ(empty.cols(), 4);
}

TEST(Npy, MalformedFilesAreRefusedWithTheFileName) {
  const std::string one = Bytes(std::bit_cast<std::uint64_t>(1.0), 8, false);
  const std::string four = one + one + one + one;
  ExpectNpyError("", "does not start with the magic");
  ExpectNpyError("%%MatrixMarket matrix array real general\n1 1\n1\n",
                 "does not start with the magic");
  ExpectNpyError("\x93NUMPY\x01", "version bytes are missing");
  ExpectNpyError(std::string("\x93NUMPY\x04\x00", 8) + "xx", "unsupported .npy format version 4.0");
  ExpectNpyError(std::string("\x93NUMPY\x01\x01", 8) + "xx", "unsupported .npy format version 1.1");
  ExpectNpyError(std::string("\x93NUMPY\x02\x00\x10", 9), "header length is missing");
  ExpectNpyError(std::string("\x93NUMPY\x01\x00\xff\x00{}", 12), "ends past the end of the file");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8', 'shape': (2, 2), }", four), "no 'fortran_order'");
  ExpectNpyError(NpyFile(1, "{'fortran_order': False, 'shape': (2, 2)}", four), "no 'descr'");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8', 'fortran_order': False}", four), "no 'shape'");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(2, 2)") + "x", four),
                 "after the header's closing '}'");
  ExpectNpyError(
      NpyFile(1, "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), 'extra': 1}", four),
      "unknown key 'extra'");
  ExpectNpyError(
      NpyFile(1, "{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (2, 2)}", four),
      "'descr' appears twice");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8' 'fortran_order': False}", four),
                 "expected ',' or '}'");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2)", four),
                 "expected ',' or '}'");
  ExpectNpyError(NpyFile(1, "{'descr: '<f8'}", four), "expected ':'");
  ExpectNpyError(NpyFile(1, "{descr: '<f8'}", four), "expected a key");
  ExpectNpyError(NpyFile(1, "['descr']", four), "the header to start with '{'");
  ExpectNpyError(NpyFile(1, Header("<c16", false, "(2, 2)"), four), "is complex");
  ExpectNpyError(NpyFile(1, Header("|f8", false, "(2, 2)"), four), "needs a byte order");
  ExpectNpyError(NpyFile(1, Header("<f2", false, "(2, 2)"), four), "unsupported size");
  ExpectNpyError(NpyFile(1, Header("<U3", false, "(2, 2)"), four), "not a real number type");
  ExpectNpyError(NpyFile(1, Header("<f16", false, "(2, 2)"), four), "not supported");
  ExpectNpyError(NpyFile(1, Header("%f8", false, "(2, 2)"), four), "unknown byte order");
  ExpectNpyError(
      NpyFile(1, "{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (2,)}", four),
      "structured dtype");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8', 'fortran_order': 0, 'shape': (2, 2)}", four),
                 "True or False");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(4)"), four), "is an integer, not a tuple");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "[2, 2]"), four), "to be a tuple");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(-2, 2)"), four), "non-negative integer");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(2 2)"), four), "expected ',' or ')'");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(2, 2"), four), "non-negative integer");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(99999999999999999999999, 2)"), four),
                 "too large");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "()"), one), "0-d array");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(1, 2, 2)"), four), "3-d array");
  ExpectNpyError(NpyFile(1, Header("<f8", false, "(100000, 100000)"), four),
                 "too large for a dense matrix");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8\\n', 'fortran_order': False, 'shape': (2, 2)}", four),
                 "escapes");
  ExpectNpyError(NpyFile(1, "{'descr': '<f8", four, false), "unterminated string");
}

TEST(Npy, TruncatedOrOverlongDataAndNonFiniteValuesAreRefused) {
  const std::string one = Bytes(std::bit_cast<std::uint64_t>(1.0), 8, false);
  const std::string header = Header("<f8", false, "(2, 2)");
  ExpectNpyError(
      NpyFile(1, header, ""),
      "truncated .npy data: shape and dtype need 32 bytes after the header, the file has 0");
  ExpectNpyError(NpyFile(2, header, one + one + one + one.substr(0, 7)), "the file has 31");
  ExpectNpyError(NpyFile(3, header, one + one + one + one + "\n"),
                 "more data than the header declares: 1 bytes");
  const std::string nan = Bytes(std::bit_cast<std::uint64_t>(std::nan("")), 8, false);
  ExpectNpyError(NpyFile(1, header, one + one + nan + one),
                 "entry (2, 1) at byte 144 is not finite (nan)");
  const std::string inf =
      Bytes(std::bit_cast<std::uint32_t>(-std::numeric_limits<float>::infinity()), 4, true);
  ExpectNpyError(NpyFile(1, Header(">f4", true, "(1, 1)"), inf), "is not finite (-inf)");
  ExpectNpyError(NpyFile(1, Header("|b1", false, "(2,)"), "\x01\x02"), "neither 0 nor 1");
}

// Random bytes, and random corruptions of a valid file, parse or throw InputError: never crash,
// hang or throw anything else (the Matrix Market fuzzer's contract, tools/fuzz).
TEST(Npy, RandomBytesNeverCrash) {
  std::mt19937_64 rng(2027);
  const std::string valid = FormatNpy(MatrixXd::Random(3, 4));
  int parsed = 0, refused = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::string bytes;
    if (trial % 4 == 0) {
      bytes.resize(rng() % 200);
      for (char& c : bytes) c = static_cast<char>(rng());
      if (trial % 8 == 0 && bytes.size() >= 8)
        bytes.replace(0, 8, std::string("\x93NUMPY\x01\x00", 8));
    } else {
      bytes = valid;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = rng() % bytes.size();
        switch (rng() % 3) {
          case 0:
            bytes[at] = static_cast<char>(rng());
            break;
          case 1:
            bytes.erase(at, 1 + rng() % 8);
            break;
          default:
            bytes.insert(at, 1, "(),:' 0123456789TFLfiub<>|"[rng() % 26]);
            break;
        }
        if (bytes.empty()) break;
      }
    }
    try {
      const MatrixXd M = ParseNpy(bytes, "fuzz.npy");
      EXPECT_TRUE(M.allFinite());
      ++parsed;
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().file, "fuzz.npy");
      ++refused;
    }
  }
  EXPECT_GT(refused, 1000);
  EXPECT_GT(parsed, 0);  // some corruptions only change values
}

TEST(Npy, ReadMatrixFileDispatchesOnTheExtension) {
  const MatrixXd M = (MatrixXd(2, 2) << 1, 2, 3, 4).finished();
  const auto npy = NpyTempPath("M.NPY"), mtx = NpyTempPath("M.mtx"), txt = NpyTempPath("M.txt");
  std::ofstream(npy, std::ios::binary) << FormatMatrixFile(npy.string(), M);
  std::ofstream(mtx, std::ios::binary) << FormatMatrixFile(mtx.string(), M, "comment");
  std::ofstream(txt, std::ios::binary) << FormatMatrixMarket(M);
  EXPECT_EQ(ReadMatrixFile(npy.string()), M);
  EXPECT_EQ(ReadMatrixFile(mtx.string()), M);
  try {
    ReadMatrixFile(txt.string());
    ADD_FAILURE() << "a .txt file was read";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, txt.string());
    EXPECT_NE(e.message().find("Matrix Market (.mtx) or NumPy (.npy)"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadMatrixFile(NpyTempPath("missing.npy").string()), InputError);
  // A Matrix Market file named .npy is refused as .npy, not guessed at.
  const auto wrong = NpyTempPath("wrong.npy");
  std::ofstream(wrong, std::ios::binary) << FormatMatrixMarket(M);
  EXPECT_THROW(ReadMatrixFile(wrong.string()), InputError);
  for (const auto& path : {npy, mtx, txt, wrong}) std::filesystem::remove(path);
}

bool NumpyAvailable() {
  return std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0;
}

// Files numpy itself writes (np.save and format.write_array at versions 1.0, 2.0, 3.0) read back;
// our file is read by np.load.
TEST(Npy, InteroperatesWithNumpy) {
  if (!NumpyAvailable()) GTEST_SKIP() << "numpy is not installed for /usr/bin/python3";
  const auto dir = NpyTempPath("numpy");
  std::filesystem::create_directories(dir);
  const MatrixXd ours = (MatrixXd(2, 3) << 0.1, -2, 3e300, -0.0, 5, 1.0 / 3).finished();
  std::ofstream((dir / "ours.npy").string(), std::ios::binary) << FormatNpy(ours);
  const std::string script =
      "import numpy as np, sys\n"
      "from numpy.lib import format as F\n"
      "d = sys.argv[1]\n"
      "a = np.arange(1, 7, dtype=np.float64).reshape(2, 3) / 4\n"
      "np.save(d + '/c_f8.npy', a)\n"
      "np.save(d + '/f_f4.npy', np.asfortranarray(a.astype('<f4')))\n"
      "np.save(d + '/be_i8.npy', (a * 4).astype('>i8'))\n"
      "np.save(d + '/be_f8_f.npy', np.asfortranarray(a.astype('>f8')))\n"
      "np.save(d + '/b1.npy', np.array([[True, False, True], [False, True, True]]))\n"
      "np.save(d + '/vec.npy', np.array([1.0, 2.0, 3.0]))\n"
      "for v in [(2, 0), (3, 0)]:\n"
      "    with open(d + '/v%d.npy' % v[0], 'wb') as f: F.write_array(f, (a * 4).astype('<i4'), "
      "version=v)\n"
      "b = np.load(d + '/ours.npy')\n"
      "expected = np.array([[0.1, -2, 3e300], [-0.0, 5, 1.0 / 3]])\n"
      "sys.exit(0 if b.dtype == np.float64 and b.shape == (2, 3) and (b == expected).all() else "
      "3)\n";
  std::ofstream((dir / "write.py").string()) << script;
  ASSERT_EQ(
      std::system(("/usr/bin/python3 " + (dir / "write.py").string() + " " + dir.string()).c_str()),
      0)
      << "numpy could not write the fixtures or read our file";
  const MatrixXd a = (MatrixXd(2, 3) << 1, 2, 3, 4, 5, 6).finished() / 4;
  EXPECT_EQ(ReadNpy((dir / "c_f8.npy").string()), a);
  EXPECT_EQ(ReadNpy((dir / "f_f4.npy").string()), a);  // quarters are exact in float
  EXPECT_EQ(ReadNpy((dir / "be_i8.npy").string()), a * 4);
  EXPECT_EQ(ReadNpy((dir / "be_f8_f.npy").string()), a);
  EXPECT_EQ(ReadNpy((dir / "b1.npy").string()), (MatrixXd(2, 3) << 1, 0, 1, 0, 1, 1).finished());
  EXPECT_EQ(ReadNpy((dir / "vec.npy").string()), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(ReadNpy((dir / "v2.npy").string()), a * 4);
  EXPECT_EQ(ReadNpy((dir / "v3.npy").string()), a * 4);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace stabilis::model
