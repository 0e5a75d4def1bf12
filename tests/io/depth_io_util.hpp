#pragma once
// Shared by the depth-frame tests of io_tests (depth_io_test.cpp,
// depth_tiff_test.cpp): files in a per-test folder, the FileError check, a
// seeded depth pattern.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <system_error>
#include <vector>

#include "nde5d/core/depth_image.hpp"
#include "nde5d/core/error.hpp"

namespace nde5d::io_test {

namespace fs = std::filesystem;

inline void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  ASSERT_TRUE(out.good()) << p;
}

inline void write_file(const fs::path& p, const std::vector<unsigned char>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  ASSERT_TRUE(out.good()) << p;
}

inline std::vector<unsigned char> read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Runs `f`, expects a FileError whose message starts with `file` and
/// contains every one of `words`.
inline void expect_file_error(const std::function<void()>& f, const fs::path& file,
                              const std::vector<std::string>& words) {
  try {
    f();
    ADD_FAILURE() << "no FileError for " << file;
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file.string() + ": ", 0), 0U) << what;
    for (const std::string& w : words)
      EXPECT_NE(what.find(w), std::string::npos) << "'" << w << "' not in: " << what;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a FileError: " << e.what();
  }
}

inline DepthImage pattern(int w, int h, std::uint32_t seed) {
  DepthImage img;
  img.width = w;
  img.height = h;
  img.depth_scale = 5000.0;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> dist(0, 65535);
  img.data.resize(static_cast<size_t>(w) * static_cast<size_t>(h));
  for (auto& v : img.data) v = static_cast<std::uint16_t>(dist(rng));
  img.data.front() = 0;
  img.data.back() = 65535;
  if (img.data.size() > 3) {
    img.data[1] = 1;
    img.data[2] = 0x0100;  // a byte swap would turn these into each other
  }
  return img;
}

class DepthIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("nde5d_depth_io_" + std::to_string(::getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  [[nodiscard]] size_t files_in_dir() const {
    return static_cast<size_t>(
        std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }
  fs::path dir_;
};

}  // namespace nde5d::io_test
