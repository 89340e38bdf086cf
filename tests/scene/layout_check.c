/* Compiles grug_layout.h as C (its static asserts run in the C compiler too) and reports the
   C view of the sizes and offsets so the C++ test can compare them. */
#include "firmware/include/grug_layout.h"

unsigned grug_layout_c_size(int which) {
  switch (which) {
  case 0:
    return (unsigned)sizeof(GrugKdNode);
  case 1:
    return (unsigned)sizeof(GrugWaldTriangle);
  case 2:
    return (unsigned)sizeof(GrugGroup);
  case 3:
    return (unsigned)sizeof(GrugBootDescriptor);
  case 4:
    return (unsigned)offsetof(GrugBootDescriptor, cam_origin);
  case 5:
    return (unsigned)sizeof(GrugBvhNode);
  case 6:
    return (unsigned)offsetof(GrugBvhNode, data);
  default:
    return 0u;
  }
}
