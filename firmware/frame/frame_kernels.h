/* Entry points of the frame kernels (frame_kernels.c) for the host program: the addresses it
   writes to the SIMT cluster's ENTRY_PC, with ARG_PTR = the boot descriptor and one thread per
   pixel (docs/frame.md). */
#ifndef FRAME_KERNELS_H
#define FRAME_KERNELS_H

void frame_kdtree_entry(void);
void frame_grug_entry(void);
void frame_bvh_entry(void);
void frame_grug_bvh_entry(void);
/* The second pass (secondary rays) of any of them, when the descriptor has a GrugSecondary
   block: its rays by the descriptor's run_kernel's structure. */
void frame_secondary_pass_entry(void);

#endif
