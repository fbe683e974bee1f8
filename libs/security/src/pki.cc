#include "tentacle/security/pki.h"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <memory>

namespace tentacle::security {
namespace {

template <class T, void (*Free)(T*)>
struct Deleter {
  void operator()(T* p) const { Free(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Bignum = std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>>;

// The OpenSSL error queue as text (and emptied), for a message.
std::string OpenSslErrors() {
  std::string text;
  for (unsigned long e; (e = ERR_get_error()) != 0;) {
    char buffer[256];
    ERR_error_string_n(e, buffer, sizeof(buffer));
    if (!text.empty()) text += "; ";
    text += buffer;
  }
  return text.empty() ? "no detail from OpenSSL" : text;
}

[[noreturn]] void Fail(const std::string& what) {
  throw SecurityError(what + " (" + OpenSslErrors() + ")");
}

Bio MemoryOf(const std::string& text) {
  Bio bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!bio) Fail("cannot allocate a buffer");
  return bio;
}

std::string TextOf(BIO* bio) {
  char* data = nullptr;
  const long size = BIO_get_mem_data(bio, &data);
  return size > 0 ? std::string(data, static_cast<std::size_t>(size)) : std::string();
}

Key ReadKey(const std::string& pem) {
  Bio bio = MemoryOf(pem);
  Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  if (!key) Fail("not a PEM private key");
  return key;
}

Cert ReadCert(const std::string& pem) {
  Bio bio = MemoryOf(pem);
  Cert cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
  if (!cert) Fail("not a PEM certificate");
  return cert;
}

std::string CertPem(X509* cert) {
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || PEM_write_bio_X509(out.get(), cert) != 1) Fail("cannot write a certificate");
  return TextOf(out.get());
}

void AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) Fail(std::string("cannot make the extension ") + value);
  const int ok = X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
  if (ok != 1) Fail(std::string("cannot add the extension ") + value);
}

// A certificate of `subject_key` named O=Tentacle, CN=name, signed by `issuer_key` (issuer:
// `issuer`, or itself when null).
Cert MakeCertificate(EVP_PKEY* subject_key, const std::string& common_name, int days, X509* issuer,
                     EVP_PKEY* issuer_key, bool ca) {
  if (days < 1) throw SecurityError("a certificate must be valid for at least one day");
  if (common_name.empty()) throw SecurityError("a certificate needs a name");
  Cert cert(X509_new());
  if (!cert || X509_set_version(cert.get(), 2) != 1) Fail("cannot make a certificate");
  // A random 63-bit serial: unique per issuer in practice, never negative.
  unsigned char serial_bytes[8];
  if (RAND_bytes(serial_bytes, sizeof(serial_bytes)) != 1) Fail("no random serial");
  serial_bytes[0] &= 0x7f;
  Bignum serial(BN_bin2bn(serial_bytes, sizeof(serial_bytes), nullptr));
  if (!serial || BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(cert.get())) == nullptr) {
    Fail("cannot set the serial");
  }
  // An hour back for hosts whose clocks differ a little.
  X509_gmtime_adj(X509_getm_notBefore(cert.get()), -3600);
  X509_gmtime_adj(X509_getm_notAfter(cert.get()), static_cast<long>(days) * 86400L);
  X509_NAME* name = X509_get_subject_name(cert.get());
  const auto* o = reinterpret_cast<const unsigned char*>("Tentacle");
  const auto* cn = reinterpret_cast<const unsigned char*>(common_name.c_str());
  if (X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, o, -1, -1, 0) != 1 ||
      X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, cn, -1, -1, 0) != 1) {
    Fail("cannot name the certificate '" + common_name + "'");
  }
  X509* signer = issuer != nullptr ? issuer : cert.get();
  if (X509_set_issuer_name(cert.get(), X509_get_subject_name(signer)) != 1 ||
      X509_set_pubkey(cert.get(), subject_key) != 1) {
    Fail("cannot fill the certificate");
  }
  AddExtension(cert.get(), signer, NID_subject_key_identifier, "hash");
  if (ca) {
    AddExtension(cert.get(), signer, NID_basic_constraints, "critical,CA:TRUE");
    // digitalSignature too: the permissions CA signs the documents itself (S/MIME).
    AddExtension(cert.get(), signer, NID_key_usage,
                 "critical,keyCertSign,cRLSign,digitalSignature");
  } else {
    AddExtension(cert.get(), signer, NID_authority_key_identifier, "keyid:always");
    AddExtension(cert.get(), signer, NID_basic_constraints, "critical,CA:FALSE");
    AddExtension(cert.get(), signer, NID_key_usage, "critical,digitalSignature,keyAgreement");
  }
  if (X509_sign(cert.get(), issuer_key, EVP_sha256()) == 0) Fail("cannot sign the certificate");
  return cert;
}

std::time_t TimeOf(const ASN1_TIME* time) {
  struct tm tm {};
  if (ASN1_TIME_to_tm(time, &tm) != 1) Fail("unreadable certificate time");
  return timegm(&tm);
}

Store StoreOf(const std::string& ca_cert_pem) {
  Cert ca = ReadCert(ca_cert_pem);
  Store store(X509_STORE_new());
  if (!store || X509_STORE_add_cert(store.get(), ca.get()) != 1) Fail("cannot hold the CA");
  return store;
}

}  // namespace

std::string GenerateKeyPem() {
  Key key(EVP_EC_gen("P-256"));
  if (!key) Fail("cannot generate an EC P-256 key");
  Bio out(BIO_new(BIO_s_mem()));
  if (!out ||
      PEM_write_bio_PrivateKey(out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    Fail("cannot write a key");
  }
  return TextOf(out.get());
}

std::string MakeCaCertificatePem(const std::string& key_pem, const std::string& common_name,
                                 int days) {
  Key key = ReadKey(key_pem);
  Cert cert = MakeCertificate(key.get(), common_name, days, nullptr, key.get(), /*ca=*/true);
  return CertPem(cert.get());
}

std::string IssueCertificatePem(const std::string& ca_cert_pem, const std::string& ca_key_pem,
                                const std::string& subject_key_pem, const std::string& common_name,
                                int days) {
  Cert ca = ReadCert(ca_cert_pem);
  Key ca_key = ReadKey(ca_key_pem);
  if (X509_check_private_key(ca.get(), ca_key.get()) != 1) {
    Fail("the CA's key is not the key of its certificate");
  }
  Key subject = ReadKey(subject_key_pem);
  Cert cert = MakeCertificate(subject.get(), common_name, days, ca.get(), ca_key.get(), false);
  return CertPem(cert.get());
}

std::string SubjectName(const std::string& cert_pem) {
  Cert cert = ReadCert(cert_pem);
  Bio out(BIO_new(BIO_s_mem()));
  // Exactly as the PKI-DH plugin prints it (PKIDH.cpp).
  if (!out || X509_NAME_print_ex(out.get(), X509_get_subject_name(cert.get()), 0,
                                 XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB) < 0) {
    Fail("cannot print the subject");
  }
  return TextOf(out.get());
}

Validity ValidityOf(const std::string& cert_pem) {
  Cert cert = ReadCert(cert_pem);
  return {TimeOf(X509_get0_notBefore(cert.get())), TimeOf(X509_get0_notAfter(cert.get()))};
}

std::string SignSmime(const std::string& signer_cert_pem, const std::string& signer_key_pem,
                      const std::string& document) {
  Cert signer = ReadCert(signer_cert_pem);
  Key key = ReadKey(signer_key_pem);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  Bio in = MemoryOf(document);
  Pkcs7 p7(PKCS7_sign(signer.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) Fail("cannot sign the document");
  Bio data = MemoryOf(document);
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || SMIME_write_PKCS7(out.get(), p7.get(), data.get(), flags) != 1) {
    Fail("cannot write the signed document");
  }
  return TextOf(out.get());
}

std::string VerifySmime(const std::string& ca_cert_pem, const std::string& smime) {
  Store store = StoreOf(ca_cert_pem);
  Bio in = MemoryOf(smime);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) Fail("not an S/MIME signed document");
  Bio out(BIO_new(BIO_s_mem()));
  if (!out || PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    Fail("the signature does not verify against the permissions CA");
  }
  return TextOf(out.get());
}

std::string CheckIssuedBy(const std::string& ca_cert_pem, const std::string& cert_pem,
                          std::time_t now) {
  Store store = StoreOf(ca_cert_pem);
  Cert cert = ReadCert(cert_pem);
  StoreCtx ctx(X509_STORE_CTX_new());
  if (!ctx || X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr) != 1) {
    Fail("cannot check the certificate");
  }
  X509_STORE_CTX_set_time(ctx.get(), 0, now);
  if (X509_verify_cert(ctx.get()) == 1) return "";
  ERR_clear_error();
  return X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get()));
}

bool SamePublicKey(const std::string& cert_a_pem, const std::string& cert_b_pem) {
  Cert a = ReadCert(cert_a_pem);
  Cert b = ReadCert(cert_b_pem);
  const bool same = EVP_PKEY_eq(X509_get0_pubkey(a.get()), X509_get0_pubkey(b.get())) == 1;
  ERR_clear_error();
  return same;
}

bool KeyMatchesCertificate(const std::string& cert_pem, const std::string& key_pem) {
  Cert cert = ReadCert(cert_pem);
  Key key = ReadKey(key_pem);
  const bool match = X509_check_private_key(cert.get(), key.get()) == 1;
  ERR_clear_error();
  return match;
}

}  // namespace tentacle::security
