// qc::TriMesh, qc::PolyMesh and every persistent mesh property name, declared once.
//
// Both kernels use double-precision points and normals (OpenMesh::Vec3d). Include this header
// before any other OpenMesh kernel header: <OpenMesh/Core/IO/MeshIO.hh> must precede the kernels.
#pragma once

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cstdint>

namespace qc {

using Vec3d = OpenMesh::Vec3d;
using Vec2d = OpenMesh::Vec2d;

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
};

/// Triangle mesh: the input M and the working mesh M' of the remesher.
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
/// Polygon mesh: quad-dominant cages (quads, triangles, n-gons with T-vertices).
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<MeshTraits>;

using VertexHandle = OpenMesh::VertexHandle;
using FaceHandle = OpenMesh::FaceHandle;
using EdgeHandle = OpenMesh::EdgeHandle;
using HalfedgeHandle = OpenMesh::HalfedgeHandle;

/// Names of persistent (named) OpenMesh properties. Every stage that stores data on a mesh beyond
/// its own call uses one of these names; nothing else is stored under a string name.
namespace prop {
inline constexpr const char* kFeatureEdge = "qc:feature_edge";        // EPropHandleT<bool>
inline constexpr const char* kFeatureVertex = "qc:feature_vertex";    // VPropHandleT<int>: 0 none, 1 on curve, 2 corner
inline constexpr const char* kSurfaceLocation = "qc:surface_location"; // VPropHandleT<SurfaceLocation> on M'
inline constexpr const char* kCreaseSharpness = "qc:crease";          // EPropHandleT<double>
inline constexpr const char* kCornerSharpness = "qc:corner";          // VPropHandleT<double>
inline constexpr const char* kTVertex = "qc:t_vertex";                // VPropHandleT<bool>
inline constexpr const char* kInputIndex = "qc:input_index";          // VPropHandleT<int>: index in the file
}  // namespace prop

/// OpenMesh's error stream off for a scope: where a refused add_face is an answer the caller
/// handles (a face that would make the mesh non-manifold), not an error to print.
class QuietOpenMeshErrors {
 public:
  QuietOpenMeshErrors() : was_on_(::omerr().is_enabled()) { ::omerr().disable(); }
  ~QuietOpenMeshErrors() {
    if (was_on_) ::omerr().enable();
  }
  QuietOpenMeshErrors(const QuietOpenMeshErrors&) = delete;
  QuietOpenMeshErrors& operator=(const QuietOpenMeshErrors&) = delete;

 private:
  bool was_on_;
};

}  // namespace qc
