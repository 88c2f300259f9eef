// Mesh reading: msc_mesh_read and the OpenMesh wrapper behind it, the one
// C++ file of libmsc (everything here is reached through extern "C").
//
// The C guards (ply_scan.c, off_scan.c, obj_scan.c, stl_scan.c) walk the buffer first and
// plan what OpenMesh may read; OpenMesh then parses it from a std::istream
// over the planned segments, under a process-wide lock (its readers are
// global objects that keep state between reads), with its log streams muted
// (libmsc never prints) and every C++ exception turned into an msc_err.
//
// Faces are taken from OpenMesh's importer as its reader hands them over, in
// file order and in the file's vertex ids, and are not added to OpenMesh's
// halfedge structure. Adding them is what makes OpenMesh duplicate vertices
// at non-manifold spots (a pinched vertex, three faces on an edge): it appends
// a copy of every vertex of the offending face after the file's vertices, so
// ids would exceed the file's count and coincident file vertices would make
// mapping copies back by position ambiguous. Capturing the faces first leaves
// nothing to map back.
//
// Polygons are fan-triangulated (v0 vi vi+1). A triangle of the fan that
// repeats a vertex is dropped, as OpenMesh's importer drops such faces, so
// "3 5 5 7" gives no triangle and a quad listing a corner twice gives one;
// faces of fewer than three vertices give none (the guards refuse faces of
// more than MSC_MAX_POLYGON). Collinear triangles are kept. Coordinates pass
// through OpenMesh's single-precision points.
#include "meshio/mesh_read.h"

// OpenMesh's VectorT leaves its default-constructed members uninitialized,
// which GCC 12 reports from inside OpenMesh's own headers.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#include <cstdlib>
#include <cstring>
#include <exception>
#include <istream>
#include <mutex>
#include <new>
#include <streambuf>
#include <vector>

namespace {

typedef OpenMesh::PolyMesh_ArrayKernelT<> PolyMesh;

// A read-only, seekable stream buffer over the plan's segments, as if they
// were one contiguous buffer (OpenMesh seeks: PLY binary after the header,
// OBJ back to the start for its second pass).
class SpanBuf : public std::streambuf {
public:
    SpanBuf(const msc_span *seg, int nseg) : seg_(seg), nseg_(nseg), start_(nseg + 1, 0)
    {
        for (int i = 0; i < nseg; i++)
            start_[i + 1] = start_[i] + seg[i].n;
        enter(0, 0);
    }

protected:
    int_type underflow() override
    {
        while (gptr() == egptr() && cur_ + 1 < nseg_)
            enter(cur_ + 1, 0);
        return gptr() < egptr() ? traits_type::to_int_type(*gptr()) : traits_type::eof();
    }

    pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                     std::ios_base::openmode which) override
    {
        off_type base = dir == std::ios_base::beg ? 0
                        : dir == std::ios_base::end ? (off_type)start_[nseg_]
                                                    : (off_type)here();
        return seekpos(base + off, which);
    }

    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        off_type p = pos;
        if (!(which & std::ios_base::in) || p < 0 || (size_t)p > start_[nseg_])
            return pos_type(off_type(-1));
        int i = 0;
        while (i + 1 < nseg_ && start_[i + 1] <= (size_t)p)
            i++;
        enter(i, (size_t)p - start_[i]);
        return pos;
    }

private:
    void enter(int i, size_t at)
    {
        cur_ = i;
        if (nseg_ == 0) {
            setg(nullptr, nullptr, nullptr);
            return;
        }
        char *b = const_cast<char *>(seg_[i].p);
        setg(b, b + at, b + seg_[i].n);
    }

    size_t here() const { return start_[cur_] + (size_t)(gptr() - eback()); }

    const msc_span *seg_;
    int nseg_;
    int cur_ = 0;
    std::vector<size_t> start_;
};

// Takes the faces as the reader hands them over instead of building
// OpenMesh's topology; vertices still go into the mesh.
class FaceCapture : public OpenMesh::IO::ImporterT<PolyMesh> {
public:
    explicit FaceCapture(PolyMesh &mesh, long ntri)
        : OpenMesh::IO::ImporterT<PolyMesh>(mesh), mesh_(mesh)
    {
        tri.reserve(3 * (size_t)ntri);
    }

    using OpenMesh::IO::ImporterT<PolyMesh>::add_face;

    OpenMesh::FaceHandle add_face(const VHandles &ix) override
    {
        int nv = (int)mesh_.n_vertices();
        npoly++;
        hash = msc__hash_step(hash, (int64_t)ix.size());
        for (const OpenMesh::VertexHandle &v : ix) {
            hash = msc__hash_step(hash, v.idx());
            if (v.idx() < 0 || v.idx() >= nv)
                bad_index = true;
        }
        for (size_t i = 1; !bad_index && i + 1 < ix.size(); i++) {
            int a = ix[0].idx(), b = ix[i].idx(), c = ix[i + 1].idx();
            if (a == b || b == c || a == c)
                continue;
            tri.push_back(a);
            tri.push_back(b);
            tri.push_back(c);
        }
        // An invalid handle makes the readers skip per-face attributes, which
        // would otherwise be written to faces that do not exist.
        return OpenMesh::FaceHandle();
    }

    void reserve(unsigned int nv, unsigned int, unsigned int) override
    {
        mesh_.reserve(nv, 0, 0);
    }

    std::vector<int> tri;
    long npoly = 0;
    uint64_t hash = MSC_HASH_SEED;
    bool bad_index = false;

private:
    PolyMesh &mesh_;
};

std::mutex openmesh_lock;

// Mutes OpenMesh's log streams for the duration of a read.
class QuietOpenMesh {
public:
    QuietOpenMesh()
        : err_(omerr().is_enabled()), log_(omlog().is_enabled()), out_(omout().is_enabled())
    {
        omerr().disable();
        omlog().disable();
        omout().disable();
    }
    ~QuietOpenMesh()
    {
        if (err_)
            omerr().enable();
        if (log_)
            omlog().enable();
        if (out_)
            omout().enable();
    }

private:
    bool err_, log_, out_;
};

const char *extension(msc_format f)
{
    return msc_format_name(f);
}

int copy_out(const PolyMesh &mesh, const FaceCapture &cap, msc_mesh *out, msc_err *err)
{
    size_t nv = mesh.n_vertices(), nt = cap.tri.size();
    out->xyz = (double *)std::malloc((nv ? nv : 1) * 3 * sizeof(double));
    out->tri = (int *)std::malloc((nt ? nt : 1) * sizeof(int));
    if (!out->xyz || !out->tri) {
        msc_mesh_free(out);
        return msc_fail(err, MSC_ENOMEM, "out of memory for a mesh of %zu vertices", nv);
    }
    for (size_t i = 0; i < nv; i++) {
        const PolyMesh::Point &p = mesh.point(OpenMesh::VertexHandle((int)i));
        for (int a = 0; a < 3; a++)
            out->xyz[3 * i + a] = p[a];
    }
    if (nt)
        std::memcpy(out->tri, cap.tri.data(), nt * sizeof(int));
    out->nv = (int)nv;
    out->nf = (int)(nt / 3);
    return MSC_OK;
}

int read_locked(const msc_read_plan *plan, msc_mesh *out, msc_err *err)
{
    std::lock_guard<std::mutex> hold(openmesh_lock);
    QuietOpenMesh quiet;
    PolyMesh mesh;
    FaceCapture cap(mesh, plan->ntri);
    SpanBuf sb(plan->seg, plan->nseg);
    std::istream in(&sb);
    OpenMesh::IO::Options opt; // no normals, colors or texture coordinates
    if (plan->fmt == MSC_FORMAT_STL)
        opt += OpenMesh::IO::Options::Binary; // what stl_scan.c shows it
    if (!OpenMesh::IO::IOManager().read(in, extension(plan->fmt), cap, opt))
        return msc_fail(err, MSC_EINPUT, "OpenMesh could not parse this %s data",
                        msc_format_name(plan->fmt));
    if ((long)mesh.n_vertices() != plan->nv || cap.npoly != plan->npoly ||
        cap.hash != plan->hash || cap.bad_index)
        return msc_fail(err, MSC_EINTERNAL, "OpenMesh read %zu vertices and %ld faces where "
                        "the checks found %ld and %ld (or different faces); please report "
                        "this file", mesh.n_vertices(), cap.npoly, plan->nv, plan->npoly);
    return copy_out(mesh, cap, out, err);
}

int plan_read(const char *buf, size_t len, msc_format fmt, int max_vertices,
              msc_read_plan *plan, msc_err *err)
{
    switch (fmt) {
    case MSC_FORMAT_PLY: return msc__plan_ply(buf, len, max_vertices, plan, err);
    case MSC_FORMAT_OFF: return msc__plan_off(buf, len, max_vertices, plan, err);
    case MSC_FORMAT_OBJ: return msc__plan_obj(buf, len, max_vertices, plan, err);
    case MSC_FORMAT_STL: return msc__plan_stl(buf, len, max_vertices, plan, err);
    default:
        /* reached with MSC_FORMAT_AUTO only: the bytes decide, so no
         * file name can help */
        return msc_fail(err, MSC_EINPUT, "unknown mesh format: the data starts with neither "
                        "'ply', 'OFF', an OBJ line ('v ...', '#') nor 'solid', and is not "
                        "binary STL (84 + 50 bytes a triangle), so it is not a PLY, OFF, OBJ "
                        "or STL mesh");
    }
}

} // namespace

extern "C" int msc__openmesh_read(const msc_read_plan *plan, msc_mesh *out, msc_err *err)
{
    std::memset(out, 0, sizeof *out);
    try {
        return read_locked(plan, out, err);
    } catch (const std::bad_alloc &) {
        msc_mesh_free(out);
        return msc_fail(err, MSC_ENOMEM, "out of memory reading the mesh");
    } catch (const std::exception &e) {
        msc_mesh_free(out);
        return msc_fail(err, MSC_EINTERNAL, "OpenMesh failed: %.200s", e.what());
    } catch (...) {
        msc_mesh_free(out);
        return msc_fail(err, MSC_EINTERNAL, "OpenMesh failed with an unknown exception");
    }
}

extern "C" int msc_mesh_read(const void *buf, size_t len, msc_format fmt,
                             const msc_read_options *opt, msc_mesh *out, msc_err *err)
{
    const char *data = static_cast<const char *>(buf);
    int max_vertices = msc__max_vertices(opt);
    msc_read_plan plan;
    int rc;
    std::memset(out, 0, sizeof *out);
    msc__plan_init(&plan, fmt);
    if (!data || !len)
        return msc_fail(err, MSC_EINPUT, "the mesh data is empty");
    if (max_vertices < 0)
        return msc_fail(err, MSC_EINPUT, "max_vertices must be positive (got %d)", max_vertices);
    if (fmt == MSC_FORMAT_AUTO)
        fmt = msc__format_sniff(data, len);
    rc = plan_read(data, len, fmt, max_vertices, &plan, err);
    if (!rc && plan.nv == 0)
        rc = msc__fail_no_vertices(err);
    else if (!rc && plan.npoly == 0)
        rc = msc__fail_no_faces(err, plan.nv);
    if (!rc)
        rc = msc__openmesh_read(&plan, out, err);
    msc__plan_free(&plan);
    if (!rc && (rc = msc_mesh_validate(out, opt, err)))
        msc_mesh_free(out);
    return rc;
}
