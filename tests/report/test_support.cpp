#include "test_support.hpp"

#include <zlib.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <future>
#include <sstream>
#include <unordered_set>

#include "awquad/io/scenario_file.hpp"

namespace awquad::report::test {

const sim::Scenario& short_scenario() {
  static const sim::Scenario sc = io::paper_scenario({{"simulation.duration", "2"}});
  return sc;
}

std::vector<sim::RunResult> run_all_cases(const sim::Scenario& sc) {
  std::vector<std::future<sim::RunResult>> f;
  for (const auto& cs : sc.cases)
    f.push_back(std::async(std::launch::async, [&sc, cs] { return sim::run_case(sc, cs); }));
  std::vector<sim::RunResult> r;
  for (auto& x : f) r.push_back(x.get());
  return r;
}

const std::vector<sim::RunResult>& short_runs() {
  static const std::vector<sim::RunResult> runs = run_all_cases(short_scenario());
  return runs;
}

std::string fresh_dir(const std::string& name) {
  const std::string d = std::string(AWQUAD_TEST_OUT_DIR) + "/" + name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace {
std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}
int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return pa <= pb && pa <= pc ? a : (pb <= pc ? b : c);
}
}  // namespace

std::string check_png(const std::string& bytes, PngInfo* info) {
  static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33 || bytes.compare(0, 8, std::string(reinterpret_cast<const char*>(sig), 8)) != 0)
    return "no PNG signature";
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  std::size_t pos = 8;
  unsigned w = 0, h = 0, depth = 0, ctype = 0, interlace = 0;
  std::string idat;
  bool iend = false;
  while (pos + 12 <= bytes.size()) {
    const std::uint32_t len = be32(b + pos);
    const std::string type(bytes.data() + pos + 4, 4);
    if (pos + 12 + len > bytes.size()) return "truncated chunk " + type;
    const unsigned char* d = b + pos + 8;
    if (type == "IHDR") {
      w = be32(d);
      h = be32(d + 4);
      depth = d[8];
      ctype = d[9];
      interlace = d[12];
    } else if (type == "IDAT") {
      idat.append(reinterpret_cast<const char*>(d), len);
    } else if (type == "IEND") {
      iend = true;
      break;
    }
    pos += 12 + len;
  }
  if (!iend) return "no IEND chunk";
  if (w == 0 || h == 0) return "no IHDR size";
  if (depth != 8 || interlace != 0) return "unsupported PNG layout (depth/interlace)";
  const unsigned ch = ctype == 2 ? 3 : ctype == 6 ? 4 : ctype == 0 ? 1 : ctype == 4 ? 2 : 0;
  if (!ch) return "unsupported PNG colour type " + std::to_string(ctype);
  const std::size_t stride = std::size_t(w) * ch;
  std::string raw((stride + 1) * h, '\0');
  uLongf raw_len = static_cast<uLongf>(raw.size());
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &raw_len,
                 reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())) != Z_OK ||
      raw_len != raw.size())
    return "IDAT does not inflate to the image size";
  std::vector<unsigned char> prev(stride, 0), cur(stride);
  std::unordered_set<std::uint32_t> colours;
  for (unsigned y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const unsigned char*>(raw.data()) + y * (stride + 1);
    const int filter = row[0];
    for (std::size_t x = 0; x < stride; ++x) {
      const int a = x >= ch ? cur[x - ch] : 0, up = prev[x], c = x >= ch ? prev[x - ch] : 0;
      int v = row[1 + x];
      switch (filter) {
        case 0: break;
        case 1: v += a; break;
        case 2: v += up; break;
        case 3: v += (a + up) / 2; break;
        case 4: v += paeth(a, up, c); break;
        default: return "bad PNG filter type";
      }
      cur[x] = static_cast<unsigned char>(v & 0xff);
    }
    for (std::size_t x = 0; x < stride; x += ch) {
      std::uint32_t col = 0;
      for (unsigned k = 0; k < ch; ++k) col = (col << 8) | cur[x + k];
      colours.insert(col);
    }
    prev.swap(cur);
  }
  if (info) *info = {w, h, colours.size()};
  return "";
}

}  // namespace awquad::report::test
