// The public-key pieces of DDS Security on OpenSSL (libcrypto, the library Fast DDS's security
// plugins use): EC P-256 keys, X.509 certificate authorities and the certificates they issue
// (ECDSA-SHA256, what the builtin PKI-DH plugin accepts), S/MIME signatures of the governance and
// permissions documents as the builtin access-control plugin reads them (detached, text), and the
// checks that plugin makes, done here first so that a bad file is an error naming it. Everything
// is PEM text in memory; folder.h writes the files.
#pragma once

#include <ctime>
#include <stdexcept>
#include <string>

namespace tentacle::security {

/// A key, certificate or signature that cannot be made, read or verified; the message says which
/// and why.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A new EC P-256 private key, PKCS#8 PEM (unencrypted: the file is 0600).
std::string GenerateKeyPem();

/// A self-signed CA certificate for `key_pem` named O=Tentacle, CN=`common_name`, valid from now
/// (minus an hour of clock skew) for `days` days.
std::string MakeCaCertificatePem(const std::string& key_pem, const std::string& common_name,
                                 int days);

/// A certificate of the key `subject_key_pem` (its public half) named O=Tentacle,
/// CN=`common_name`, issued and signed by the CA (`ca_cert_pem`, `ca_key_pem`), valid for `days`.
std::string IssueCertificatePem(const std::string& ca_cert_pem, const std::string& ca_key_pem,
                                const std::string& subject_key_pem, const std::string& common_name,
                                int days);

/// The certificate's subject as the access-control plugin compares it with a grant's
/// subject_name (RFC 2253: "CN=sensing,O=Tentacle").
std::string SubjectName(const std::string& cert_pem);

/// The certificate's validity, Unix seconds.
struct Validity {
  std::time_t not_before = 0, not_after = 0;
};
Validity ValidityOf(const std::string& cert_pem);

/// `document` signed by the signer as S/MIME (multipart/signed, detached, text), as
/// `openssl smime -sign -text` writes it and Fast DDS reads it.
std::string SignSmime(const std::string& signer_cert_pem, const std::string& signer_key_pem,
                      const std::string& document);

/// Verifies an S/MIME document against the CA certificate the way Fast DDS does (PKCS7_verify
/// with the CA as the only trust anchor) and returns the signed content. SecurityError when the
/// signature does not verify (another signer, an altered document) or the text is not S/MIME.
std::string VerifySmime(const std::string& ca_cert_pem, const std::string& smime);

/// "" when `cert_pem` was issued by `ca_cert_pem` and both are valid at `now`; otherwise why not.
std::string CheckIssuedBy(const std::string& ca_cert_pem, const std::string& cert_pem,
                          std::time_t now);

/// True when both certificates hold the same public key (one authority under two names).
bool SamePublicKey(const std::string& cert_a_pem, const std::string& cert_b_pem);

/// True when `key_pem` is the private key of `cert_pem`'s public key.
bool KeyMatchesCertificate(const std::string& cert_pem, const std::string& key_pem);

}  // namespace tentacle::security
