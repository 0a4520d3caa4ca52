//! Load-case sweeps, the parts that need no compiled model: the designs' cases
//! ([`design`], plain numbers, used by the elaborator) and the result table ([`table`]:
//! streamed CSV rows, resume, envelope, Arrow IPC), and the job-array script that runs a
//! sweep's shards on a Slurm cluster ([`slurm`]), and the plots of its results against the swept
//! parameters ([`plot`]). Running the cases is `analysis::sweep`.

pub mod design;
pub mod plot;
pub mod slurm;
pub mod table;
