#include "cairn/core/md5.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace cairn {
namespace {

std::string md5_of(std::string_view s) {
  Md5 m;
  m.update(s);
  return m.finish_hex();
}

TEST(Md5, MatchesRfc1321TestSuite) {
  // RFC 1321 appendix A.5.
  EXPECT_EQ(md5_of(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(md5_of("a"), "0cc175b9c0f1b6a831c399e269772661");
  EXPECT_EQ(md5_of("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(md5_of("message digest"), "f96b697d7cb7938d525a2f31aaf161d0");
  EXPECT_EQ(md5_of("abcdefghijklmnopqrstuvwxyz"), "c3fcd3d76192e4007dfb496cca67e13b");
  EXPECT_EQ(md5_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"),
            "d174ab98d277d9f5a5611c2c9f419d9f");
  EXPECT_EQ(md5_of("12345678901234567890123456789012345678901234567890123456789012345678901234567890"),
            "57edf4a22be3c955ac49da2e2107b67a");
}

TEST(Md5, IncrementalUpdatesEqualOneShotAtEveryPaddingBoundary) {
  std::string text;
  for (int i = 0; i < 300; ++i) text.push_back(static_cast<char>('a' + (i * 7) % 26));
  for (std::size_t len : {55U, 56U, 57U, 63U, 64U, 65U, 119U, 120U, 128U, 300U}) {
    const std::string_view whole(text.data(), len);
    Md5 pieces;
    for (std::size_t i = 0; i < len; i += 13) pieces.update(whole.substr(i, 13));
    EXPECT_EQ(pieces.finish_hex(), md5_of(whole)) << len;
  }
}

TEST(Md5, FinishResetsToEmptyState) {
  Md5 m;
  m.update(std::string_view("abc"));
  (void)m.finish();
  EXPECT_EQ(m.finish_hex(), "d41d8cd98f00b204e9800998ecf8427e");
}

TEST(Md5, MillionAsMatchesKnownDigest) {
  const std::vector<std::byte> a(1'000'000, std::byte{'a'});
  EXPECT_EQ(Md5::hex_of(a), "7707d6ae4e027c70eea2a935c2296f21");
}

}  // namespace
}  // namespace cairn
