// pki.h: certificates issued and checked as the PKI-DH plugin checks them (issuer, validity,
// key), subjects as the access-control plugin prints them, and S/MIME signatures that verify
// against their CA only and only unaltered.
#include "tentacle/security/pki.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <ctime>

namespace tentacle::security {
namespace {

std::string WithoutCr(std::string text) {
  text.erase(std::remove(text.begin(), text.end(), '\r'), text.end());
  return text;
}

struct Ca {
  std::string key = GenerateKeyPem();
  std::string cert;
  explicit Ca(const std::string& name, int days = 30)
      : cert(MakeCaCertificatePem(key, name, days)) {}
};

TEST(Pki, IssuesCertificatesThatCheckAgainstTheirCaOnly) {
  const Ca ca("test identity CA"), other("someone else's CA");
  const std::string key = GenerateKeyPem();
  const std::string cert = IssueCertificatePem(ca.cert, ca.key, key, "sensing", 10);
  const std::time_t now = std::time(nullptr);
  EXPECT_EQ(CheckIssuedBy(ca.cert, cert, now), "");
  EXPECT_NE(CheckIssuedBy(other.cert, cert, now), "");
  EXPECT_EQ(SubjectName(cert), "CN=sensing,O=Tentacle");
  EXPECT_TRUE(KeyMatchesCertificate(cert, key));
  EXPECT_FALSE(KeyMatchesCertificate(cert, GenerateKeyPem()));
  const Validity v = ValidityOf(cert);
  EXPECT_NEAR(static_cast<double>(v.not_after - now), 10 * 86400.0, 120.0);
  EXPECT_LT(v.not_before, now);
  // Expired 11 days on.
  EXPECT_NE(CheckIssuedBy(ca.cert, cert, now + 11 * 86400).find("expired"), std::string::npos);
  EXPECT_FALSE(SamePublicKey(ca.cert, other.cert));
  EXPECT_TRUE(SamePublicKey(ca.cert, MakeCaCertificatePem(ca.key, "the same key renamed", 5)));
}

TEST(Pki, RefusesACaKeyThatIsNotTheCas) {
  const Ca ca("a CA");
  EXPECT_THROW(IssueCertificatePem(ca.cert, GenerateKeyPem(), GenerateKeyPem(), "x", 1),
               SecurityError);
  EXPECT_THROW(IssueCertificatePem(ca.cert, ca.key, GenerateKeyPem(), "x", 0), SecurityError);
  EXPECT_THROW(SubjectName("not a certificate"), SecurityError);
}

TEST(Pki, SmimeVerifiesAgainstTheSignersCaAndOnlyUnaltered) {
  const Ca ca("permissions CA"), other("another CA");
  const std::string document = "<dds>\n  <grant name=\"control\"/>\n</dds>\n";
  const std::string signed_text = SignSmime(ca.cert, ca.key, document);
  EXPECT_NE(signed_text.find("multipart/signed"), std::string::npos);
  EXPECT_EQ(WithoutCr(VerifySmime(ca.cert, signed_text)), document);
  EXPECT_THROW(VerifySmime(other.cert, signed_text), SecurityError);
  std::string altered = signed_text;
  altered.replace(altered.find("control"), 7, "sensing");
  EXPECT_THROW(VerifySmime(ca.cert, altered), SecurityError);
  EXPECT_THROW(VerifySmime(ca.cert, document), SecurityError);  // not signed at all
}

}  // namespace
}  // namespace tentacle::security
