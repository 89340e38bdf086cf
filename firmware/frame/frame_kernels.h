/* Entry points of the frame kernels (frame_kernels.c) for the host program: the addresses it
   writes to the SIMT cluster's ENTRY_PC, with ARG_PTR = the boot descriptor and one thread per
   pixel (docs/frame.md). */
#ifndef FRAME_KERNELS_H
#define FRAME_KERNELS_H

void frame_kdtree_entry(void);
void frame_grug_entry(void);
/* The second pass (secondary rays), when the descriptor has a GrugSecondary block. */
void frame_kdtree_secondary_entry(void);
void frame_grug_secondary_entry(void);

#endif
