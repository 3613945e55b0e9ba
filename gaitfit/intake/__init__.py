"""Files, videos and simulated runs -> trials for the fit: the --trial spec, marker files of any
format, video trials, the files of a simulated run or cohort."""
