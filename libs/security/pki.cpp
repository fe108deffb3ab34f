#include "security/pki.h"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <ctime>
#include <memory>
#include <utility>
#include <vector>

namespace rdip::security {
namespace {

template <class T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO, BIO_free_all>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;

// OpenSSL's reason for the last failure (its error queue emptied), or `fallback`.
std::string ssl_reason(const char* fallback) {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return fallback;
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

Bio read_bio(const std::string& s) { return Bio(BIO_new_mem_buf(s.data(), static_cast<int>(s.size()))); }
std::string bio_text(BIO* b) {
  char* p = nullptr;
  const long n = BIO_get_mem_data(b, &p);
  return n > 0 ? std::string(p, static_cast<std::size_t>(n)) : std::string();
}

Result<Cert> parse_certificate(const std::string& pem) {
  Bio b = read_bio(pem);
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) return Error{"not a PEM certificate (" + ssl_reason("no certificate") + ")"};
  return c;
}
Result<Key> parse_key(const std::string& pem) {
  Bio b = read_bio(pem);
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) return Error{"not a PEM private key (" + ssl_reason("no key") + ")"};
  return k;
}

Result<Key> make_key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) return Error{"cannot make a P-256 key: " + ssl_reason("EVP_EC_gen failed")};
  return k;
}

Status add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) return Error{std::string("cannot make the extension ") + value + ": " + ssl_reason("")};
  const int ok = X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
  if (!ok) return Error{"cannot add an extension: " + ssl_reason("")};
  return Status::Ok();
}

// A certificate for `key` named CN=common_name,O=rdip, signed by (issuer, issuer_key); a CA when
// issuer is null (self-signed).
Result<KeyPair> make_certificate(const std::string& common_name, Validity v, Key key, X509* issuer,
                                 EVP_PKEY* issuer_key) {
  Cert c(X509_new());
  if (!c) return Error{"out of memory"};
  X509_set_version(c.get(), 2);  // v3
  std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>> serial(BN_new());
  BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(c.get()));
  ASN1_TIME_set(X509_getm_notBefore(c.get()), static_cast<time_t>(v.not_before));
  ASN1_TIME_set(X509_getm_notAfter(c.get()), static_cast<time_t>(v.not_after));
  X509_NAME* name = X509_get_subject_name(c.get());
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>("rdip"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(common_name.c_str()),
                             -1, -1, 0);
  const bool ca = issuer == nullptr;
  X509_set_issuer_name(c.get(), ca ? name : X509_get_subject_name(issuer));
  X509_set_pubkey(c.get(), key.get());
  X509* signer = ca ? c.get() : issuer;
  using Extensions = std::vector<std::pair<int, const char*>>;
  const Extensions extensions = ca ? Extensions{{NID_basic_constraints, "critical,CA:TRUE"},
                                                {NID_key_usage, "critical,keyCertSign,cRLSign,digitalSignature"},
                                                {NID_subject_key_identifier, "hash"}}
                                   : Extensions{{NID_basic_constraints, "critical,CA:FALSE"},
                                                {NID_key_usage, "critical,digitalSignature,keyAgreement"},
                                                {NID_subject_key_identifier, "hash"},
                                                {NID_authority_key_identifier, "keyid"}};
  for (const auto& [nid, value] : extensions)
    if (Status st = add_extension(c.get(), signer, nid, value); !st) return Error{st.message()};
  if (X509_sign(c.get(), ca ? key.get() : issuer_key, EVP_sha256()) == 0)
    return Error{"cannot sign the certificate: " + ssl_reason("X509_sign failed")};
  Bio cert_out(BIO_new(BIO_s_mem())), key_out(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509(cert_out.get(), c.get()) ||
      !PEM_write_bio_PrivateKey(key_out.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr))
    return Error{"cannot write PEM: " + ssl_reason("")};
  return KeyPair{bio_text(cert_out.get()), bio_text(key_out.get())};
}

}  // namespace

std::string utc_text(std::int64_t t, const char* format) {
  const std::time_t tt = static_cast<std::time_t>(t);
  std::tm tm{};
  gmtime_r(&tt, &tm);
  char buf[40];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

Result<KeyPair> make_ca(const std::string& common_name, Validity v) {
  auto k = make_key();
  if (!k) return Error{k.message()};
  return make_certificate(common_name, v, std::move(*k), nullptr, nullptr);
}

Result<KeyPair> issue(const KeyPair& ca, const std::string& common_name, Validity v) {
  auto ca_cert = parse_certificate(ca.certificate);
  if (!ca_cert) return Error{"the CA certificate is " + ca_cert.message()};
  auto ca_key = parse_key(ca.private_key);
  if (!ca_key) return Error{"the CA key is " + ca_key.message()};
  auto k = make_key();
  if (!k) return Error{k.message()};
  return make_certificate(common_name, v, std::move(*k), ca_cert->get(), ca_key->get());
}

Result<std::string> smime_sign(const std::string& text, const KeyPair& signer) {
  auto cert = parse_certificate(signer.certificate);
  if (!cert) return Error{"the signer's certificate is " + cert.message()};
  auto key = parse_key(signer.private_key);
  if (!key) return Error{"the signer's key is " + key.message()};
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in = read_bio(text);
  Pkcs7 p7(PKCS7_sign(cert->get(), key->get(), nullptr, in.get(), flags));
  if (!p7) return Error{"cannot sign: " + ssl_reason("PKCS7_sign failed")};
  Bio out(BIO_new(BIO_s_mem()));
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags))
    return Error{"cannot write the S/MIME message: " + ssl_reason("")};
  return bio_text(out.get());
}

Result<std::string> subject_name(const std::string& certificate_pem) {
  auto c = parse_certificate(certificate_pem);
  if (!c) return Error{c.message()};
  Bio out(BIO_new(BIO_s_mem()));
  // RFC 2253 order (most specific first) without spaces: "CN=controller,O=rdip".
  X509_NAME_print_ex(out.get(), X509_get_subject_name(c->get()), 0, XN_FLAG_RFC2253);
  return bio_text(out.get());
}

Result<Validity> certificate_validity(const std::string& certificate_pem) {
  auto c = parse_certificate(certificate_pem);
  if (!c) return Error{c.message()};
  std::tm from{}, to{};
  if (!ASN1_TIME_to_tm(X509_get0_notBefore(c->get()), &from) || !ASN1_TIME_to_tm(X509_get0_notAfter(c->get()), &to))
    return Error{"the certificate's validity cannot be read"};
  return Validity{static_cast<std::int64_t>(timegm(&from)), static_cast<std::int64_t>(timegm(&to))};
}

Status verify_certificate(const std::string& certificate_pem, const std::string& ca_pem, std::int64_t now) {
  auto c = parse_certificate(certificate_pem);
  if (!c) return Error{c.message()};
  auto ca = parse_certificate(ca_pem);
  if (!ca) return Error{"the CA certificate is " + ca.message()};
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca->get());
  StoreCtx ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), c->get(), nullptr);
  X509_STORE_CTX_set_time(ctx.get(), 0, static_cast<time_t>(now));
  if (X509_verify_cert(ctx.get()) == 1) return Status::Ok();
  const int e = X509_STORE_CTX_get_error(ctx.get());
  ERR_clear_error();
  auto v = certificate_validity(certificate_pem);
  if (e == X509_V_ERR_CERT_HAS_EXPIRED && v) return Error{"expired on " + utc_text(v->not_after)};
  if (e == X509_V_ERR_CERT_NOT_YET_VALID && v) return Error{"not valid before " + utc_text(v->not_before)};
  if (e == X509_V_ERR_UNABLE_TO_GET_ISSUER_CERT_LOCALLY || e == X509_V_ERR_CERT_SIGNATURE_FAILURE ||
      e == X509_V_ERR_DEPTH_ZERO_SELF_SIGNED_CERT || e == X509_V_ERR_UNABLE_TO_VERIFY_LEAF_SIGNATURE)
    return Error{std::string("not signed by the CA (") + X509_verify_cert_error_string(e) + ")"};
  return Error{X509_verify_cert_error_string(e)};
}

Status verify_key_pair(const std::string& certificate_pem, const std::string& private_key_pem) {
  auto c = parse_certificate(certificate_pem);
  if (!c) return Error{c.message()};
  auto k = parse_key(private_key_pem);
  if (!k) return Error{k.message()};
  if (X509_check_private_key(c->get(), k->get()) != 1) {
    ERR_clear_error();
    return Error{"the private key does not belong to the certificate"};
  }
  return Status::Ok();
}

Result<std::string> verify_smime(const std::string& smime, const std::string& ca_pem) {
  auto ca = parse_certificate(ca_pem);
  if (!ca) return Error{"the CA certificate is " + ca.message()};
  Bio in = read_bio(smime);
  BIO* content = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) return Error{"not an S/MIME signed document (" + ssl_reason("no PKCS#7 signature") + ")"};
  if (content == nullptr) return Error{"an S/MIME document without its clear-text content"};
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca->get());
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1)
    return Error{"its signature does not verify against the CA (" + ssl_reason("PKCS7_verify failed") + ")"};
  return bio_text(out.get());
}

}  // namespace rdip::security
