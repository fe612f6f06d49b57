/* The EtherCAT master interface of 06_own_master.c: what the example's controller needs
 * from a master it owns. Not part of tpj. A SOEM application implements it with SOEM
 * (the comments name the SOEM call at each place); libtpj_sim_master.so
 * (crates/tpj-sim-master) implements it on tpj's emulated drives, `sim:N`, so that the
 * example runs without a network or root.
 *
 * The process image is two byte arrays, outputs and inputs, little-endian as EtherCAT
 * carries them; each drive has a block in each (SOEM: ec_slave[i].outputs and
 * ec_slave[i].inputs point into the IOmap). The emulated drives get tpj's CSP mapping,
 * 12 output and 14 input bytes per drive, blocks back to back in bus order:
 *
 *   outputs (RxPDO 0x1600)                 inputs (TxPDO 0x1A00)
 *   0  controlword      0x6040  uint16     0  statusword          0x6041  uint16
 *   2  target position  0x607A  int32      2  position actual     0x6064  int32
 *   6  velocity offset  0x60B1  int32      6  velocity actual     0x606C  int32
 *  10  torque offset    0x60B2  int16     10  torque actual       0x6077  int16
 *                                         12  error code          0x603F  uint16
 *
 * master_drive_image says where each drive's block and objects are. Functions return
 * 0 or a count on success and -1 on an error (a NULL handle, no such drive). */
#ifndef TPJ_EXAMPLES_MASTER_H
#define TPJ_EXAMPLES_MASTER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct Master Master;

/* Where one drive's data lies, bytes: its blocks' offsets in the output and input
 * images and their sizes, and each object's offset within its block (-1: not mapped). */
typedef struct MasterDriveImage {
    size_t outputs, output_bytes, inputs, input_bytes;
    int32_t controlword, target_position, velocity_offset, torque_offset;
    int32_t statusword, position_actual, velocity_actual, torque_actual, error_code;
} MasterDriveImage;

/* Opens the bus, finds the drives, maps their PDOs for CSP and takes them to SAFE-OP
 * with OP requested, for a servo period of `period_ns` (SOEM: ec_init, ec_config_init,
 * the drives' CSP mode and PDO assignment by SDO, ec_config_map, ec_configdc, then
 * EC_STATE_OPERATIONAL written with ec_writestate). On an error, -1 and the reason in
 * `error` (`error_len` bytes). */
int master_open(const char *interface, uint64_t period_ns, Master **master, char *error,
                size_t error_len);
/* Number of drives (SOEM: ec_slavecount). */
size_t master_drive_count(Master *master);
int master_drive_image(Master *master, size_t drive, MasterDriveImage *image);
/* The output image, written before each send, and the input image, as the last receive
 * left it; `*len` gets their size (SOEM: the IOmap). */
uint8_t *master_outputs(Master *master, size_t *len);
const uint8_t *master_inputs(Master *master, size_t *len);
/* Sends the outputs in this cycle's frame (SOEM: ec_send_processdata): 0 when the frame
 * went around. */
int master_send_processdata(Master *master);
/* The inputs of the frame into the input image; its working counter, or -1 when no
 * frame came back (SOEM: ec_receive_processdata(EC_TIMEOUTRET)). */
int master_receive_processdata(Master *master);
/* Working counter of a frame every SubDevice answered (SOEM: expectedWKC, from
 * ec_group[0].outputsWKC * 2 + ec_group[0].inputsWKC). */
int master_expected_wkc(Master *master);
/* 1 when the last frame found every SubDevice in OP (SOEM:
 * ec_statecheck(0, EC_STATE_OPERATIONAL, timeout) == EC_STATE_OPERATIONAL). */
int master_all_op(Master *master);
/* Takes the bus to INIT and frees the master (SOEM: EC_STATE_INIT written, ec_close). */
void master_close(Master *master);

#ifdef __cplusplus
}
#endif
#endif
