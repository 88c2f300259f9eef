/* libFuzzer harness for the request boundary of mscd
 * (server/net/request_decode.c over protobuf-c's unpack) and the parameter
 * conversions behind it (server/requests/pbconv.c): any frame body must decode to a
 * request or be refused with a status, and a decoded request must survive
 * a pack and unpack again and pass the same string check; a submit's
 * parameters are converted to core parameters, checked
 * (msc_params_check), and converted back. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "requests/pbconv.h"
#include "net/request_decode.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_params(const Msc__Request *req)
{
    const Msc__Params *in = req->body_case == MSC__REQUEST__BODY_SUBMIT ? req->submit->params : NULL;
    msc_params p;
    msc_err err;
    pbconv_params_to_core(in, &p);
    if (msc_params_check(&p, 2 + (int)(req->submit->n_sha256 % 8), &err) == MSC_OK) {
        Msc__Params *back = pbconv_params_from_core(&p);
        if (!back)
            abort();
        msc_params q;
        pbconv_params_to_core(back, &q);
        if (memcmp(&p, &q, sizeof p))
            abort(); /* the conversions lose or change a parameter */
        msc__params__free_unpacked(back, NULL);
    }
}

static void check_repack(const Msc__Request *req)
{
    size_t n = msc__request__get_packed_size(req);
    uint8_t *buf = malloc(n ? n : 1);
    if (msc__request__pack(req, buf) != n)
        abort();
    Msc__Request *again;
    char why[512];
    if (request_decode(buf, n, &again, why, sizeof why) != REQUEST_OK ||
        again->body_case != req->body_case)
        abort();
    msc__request__free_unpacked(again, NULL);
    free(buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    Msc__Request *req;
    char why[512];
    int rc = request_decode(data, size, &req, why, sizeof why);
    if (rc == REQUEST_BAD_STRING && !why[0])
        abort(); /* a refused string is named */
    if (rc != REQUEST_OK) {
        if (req)
            abort();
        return 0;
    }
    check_repack(req);
    if (req->body_case == MSC__REQUEST__BODY_SUBMIT)
        check_params(req);
    msc__request__free_unpacked(req, NULL);
    return 0;
}
