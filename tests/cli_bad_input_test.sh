#!/usr/bin/env bash
# The bad-input catalogue: every case must exit 2 (not 1, not a crash) with a message
# matching its pattern (the bad value or flag), within 20 s, and leave its output folder
# exactly as it was (no partial or temporary files). One line per case.
# Refusals that need a finished run (--out reuse, flags with --resume) are in cli_test.sh;
# --kt-ratio in cli_friction_test.sh; bench --repeats/--scenes in cli_bench_test.sh.
# Usage: cli_bad_input_test.sh LOOSEPACK_BINARY
set -uo pipefail
bin=$1
source "$(dirname "$0")/cli_common.sh"
scenes="$(dirname "$0")/../data/scenes"
in="$work/in"
out="$work/out"
mkdir -p "$in"

# Lists every file under a folder with its checksum (hidden temporaries included).
snapshot() { (cd "$1" && find . -mindepth 1 -printf '%p %s\n' | sort && find . -type f -exec md5sum {} + | sort); }

# c NAME PATTERN ARGS...: loosepack ARGS exits 2, stderr matches PATTERN (an ERE, any case),
# and $out (empty) is left empty. Bash builtins only around the call: forks are slow on a
# loaded machine.
shopt -s nullglob dotglob nocasematch
mkdir -p "$out"
c() {
  local name=$1 pattern=$2 message="" left
  shift 2
  timeout 20 "$bin" "$@" >"$work/stdout" 2>"$work/err"
  local got=$?
  read -r -d '' message <"$work/err"
  left=("$out"/*)
  if [ "$got" -ne 2 ]; then
    fail "$name: exited $got, expected 2: ${message:0:300}"
  elif ! [[ $message =~ $pattern ]]; then
    fail "$name: stderr does not match '$pattern': ${message:0:300}"
  elif [ ${#left[@]} -ne 0 ]; then
    fail "$name: left files in the output folder: ${left[*]}"
    rm -rf "${left[@]}"
  else
    pass
  fi
}

# s NAME PATTERN READER JSON: the state JSON (one line) fed to `loosepack READER`.
s() {
  local name=$1 pattern=$2 reader=$3
  printf '%s' "$4" >"$in/$name.json"
  case $reader in
    minimise) c "$name" "$pattern" minimise "$in/$name.json" --out "$out/o.json" --report "$out/r.json" --quiet ;;
    analyse) c "$name" "$pattern" analyse "$in/$name.json" --json "$out/a.json" --quiet ;;
    export) c "$name" "$pattern" export "$in/$name.json" --xyz "$out/o.xyz" ;;
  esac
}

F='"format": "loosepack-state/1"'
ok2="$F, \"dim\": 2, \"box\": [10, 10], \"mu\": 0"
two='"diameters": [1, 1], "positions": [[1, 1], [1.9, 1]]'
printf '{%s, %s}' "$ok2" "$two" >"$in/pair.json"
printf '{%s, "dim": 2, "box": [10, 10], "mu": 0.5, %s}' "$F" "$two" >"$in/fpair.json"
: >"$in/empty.json"

# --- command line ---------------------------------------------------------------------
c unknown-subcommand   'frobnicate'                   frobnicate
c unknown-flag         'frobnicate'                   decompress --frobnicate 3 --out "$out/run"
c missing-value        '--n'                          decompress --out "$out/run" --n
c n-too-small          'n must be at least 2, got 1'  decompress --n 1 --out "$out/run"
c n-negative           'got -5'                       decompress --n -5 --out "$out/run"
c threads-0            'threads.*0'                   decompress --threads 0 --out "$out/run"
c threads-text         'threads.*two'                 minimise "$in/pair.json" --out "$out/o.json" --threads two
c sweep-threads-0      'threads.*0'                   sweep --threads 0 --out "$out/sweep"
c n-not-integer        "got '1.5'"                    decompress --n 1.5 --out "$out/run"
c n-beyond-int         '3000000000'                   decompress --n 3000000000 --out "$out/run"
c n-beyond-int64       '99999999999999999999999'      decompress --n 99999999999999999999999 --out "$out/run"
c n-beyond-memory      'needs about .* TB.*only .* available' decompress --dim 2 --n 2000000000 --out "$out/run"
c n-beyond-memory-3d   'needs about .*B.*available'   decompress --dim 3 --n 90000000 --mu 0.5 --out "$out/run"
c dim-4                'dim must be 2 or 3, got 4'    decompress --dim 4 --out "$out/run"
c dim-text             'dim.*two|two.*dim'            decompress --dim two --out "$out/run"
c phi-init-above-1     'phi-init.*1.5'                decompress --phi-init 1.5 --out "$out/run"
c phi-init-zero        'phi-init.*got 0'              decompress --phi-init 0 --out "$out/run"
c phi-init-nan         'phi-init.*nan'                decompress --phi-init nan --out "$out/run"
c mu-negative          'mu must be >= 0, got -1'      decompress --mu -1 --out "$out/run"
c mu-nan               'mu.*nan'                      decompress --mu nan --out "$out/run"
c mu-inf               'mu.*inf'                      decompress --mu inf --out "$out/run"
c tol-nan              'tol.*nan'                     decompress --tol nan --out "$out/run"
c resolution-zero      'resolution.*got 0'            decompress --resolution 0 --out "$out/run"
c max-evals-zero       'max_force_evals.*got 0'       decompress --max-evals 0 --out "$out/run"
c commit-interval-neg  'commit interval must be >= 0, got -5' decompress --commit-interval -5 --out "$out/run"
c seed-negative        "seed.*'-1'"                   decompress --seed -1 --out "$out/run"
c seed-text            "seed.*'abc'"                  decompress --seed abc --out "$out/run"
c seed-beyond-uint64   '18446744073709551616'         decompress --seed 18446744073709551616 --out "$out/run"
c minimiser-unknown    'minimiser.*damped'            decompress --minimiser damped --out "$out/run"
c history-unknown      'history.*sometimes'           decompress --history sometimes --out "$out/run"
c history-reset-0      'reset=0'                      decompress --history reset=0 --out "$out/run"
c prep-unknown         'prep.*warm'                   decompress --prep warm --out "$out/run"
c friction-with-cg     'minimiser cg needs an energy' decompress --mu 0.5 --minimiser cg --friction-solver coulomb --out "$out/run"
c friction-solver      'friction solver must be'      decompress --mu 0.5 --friction-solver sometimes --out "$out/run"
c max-step-beyond      'max step must lie'            decompress --max-step 0.9 --out "$out/run"
c max-step-nan         'max step must lie'            decompress --max-step nan --out "$out/run"
c prep-step-negative   'prep step must lie'           decompress --prep-step -1e-3 --out "$out/run"
c prep-max-evals-0     'prep max evals must be'       decompress --prep-max-evals 0 --out "$out/run"
c prep-relax-unknown   'prep relaxation must be md'   decompress --prep quench --prep-relaxation anneal --out "$out/run"
c md-step-unstable     'md time step 0.9 is at or above the stability bound' decompress --prep quench --mu 0.5 --md-time-step 0.9 --out "$out/run"
c md-drag-negative     'drag must be >= 0, got -0.1'  decompress --prep quench --md-drag -0.1 --out "$out/run"
c md-restitution-2     'restitution must be in \[0, 1\], got 2' decompress --prep quench --md-restitution 2 --out "$out/run"
c md-max-steps-0       'max steps must be > 0, got 0' decompress --prep quench --md-max-steps 0 --out "$out/run"
# Size distributions (--dist, --diameters): every bad value named, in decompress, sweep and random.
printf '1\n1.2\n0.9\n1.1\n' >"$in/d4.txt"
printf '1\n1.2\n-0.5\n' >"$in/dneg.txt"
printf '1\n1.2\nwide\n' >"$in/dtext.txt"
printf '1\nnan\n' >"$in/dnan.txt"
printf '# only a comment\n' >"$in/dnone.txt"
c dist-unknown         "--dist must be default, mono, .*got 'poly'" decompress --dist poly --out "$out/run"
c dist-ratio-below-1   'RATIO .* must be >= 1, got 0.7' decompress --dist bidisperse:0.7 --out "$out/run"
c dist-ratio-negative  'must be >= 1, got -1.4'       decompress --dist bidisperse:-1.4 --out "$out/run"
c dist-fraction-1      'FRACTION .* must lie in .0, 1., got 1.5' decompress --dist bidisperse:1.4:1.5 --out "$out/run"
c dist-uniform-zero    'MIN must be > 0, got 0'       decompress --dist uniform:0:1 --out "$out/run"
c dist-uniform-order   'MAX must be >= MIN .1.2., got 0.8' decompress --dist uniform:1.2:0.8 --out "$out/run"
c dist-lognormal-mean  'MEAN must be > 0, got -1'     decompress --dist lognormal:-1:0.1 --out "$out/run"
c dist-lognormal-nan   "SIGMA must be a finite number, got 'nan'" decompress --dist lognormal:1:nan --out "$out/run"
c dist-missing-value   'expected uniform:MIN:MAX'     decompress --dist uniform:1 --out "$out/run"
c dist-box-too-small   'largest diameter 10 is not below half the box side' decompress --n 8 --dist bidisperse:10:0.9 --out "$out/run"
c dist-and-diameters   '--dist and --diameters exclude each other' decompress --dist mono --diameters "$in/d4.txt" --out "$out/run"
c diameters-count      'holds 4 diameters, but --n is 64' decompress --n 64 --diameters "$in/d4.txt" --out "$out/run"
c diameters-negative   'dneg.txt:3: diameter -0.5 must be finite and > 0' decompress --diameters "$in/dneg.txt" --out "$out/run"
c diameters-text       "dtext.txt:3: 'wide' is not a number" decompress --diameters "$in/dtext.txt" --out "$out/run"
c diameters-nan        'dnan.txt:2: diameter nan must be' decompress --diameters "$in/dnan.txt" --out "$out/run"
c diameters-empty      'holds 0 diameters, expected at least 2' decompress --diameters "$in/dnone.txt" --out "$out/run"
c diameters-missing    'nofile.txt: no such file'     decompress --diameters "$in/nofile.txt" --out "$out/run"
c diameters-box        'largest diameter 1.2 is not below half the box side' decompress --dim 2 --diameters "$in/d4.txt" --out "$out/run"
c dist-given           'the diameters are those of a start state' decompress --dist given --out "$out/run"
c random-dist-ratio    'must be >= 1, got 0.5'        random --dist bidisperse:0.5 --out "$out/r.json"
c random-diameters     'holds 4 diameters, but --n is 5' random --n 5 --diameters "$in/d4.txt" --out "$out/r.json"
c sweep-dist-sigma     'SIGMA .* must be >= 0, got -0.2' sweep --dist lognormal:1:-0.2 --out "$out/sw" --tasks -
c sweep-diameters-n    'holds 4 diameters, but n = 1024' sweep --diameters "$in/d4.txt" --out "$out/sw" --tasks -
c random-phi-1         'phi must lie in .0, 1., got 1' random --phi 1 --out "$out/r.json"
c random-n-0           'n must be at least 2, got 0'  random --n 0 --out "$out/r.json"
c random-phi-0         'phi must lie in .0, 1., got 0' random --phi 0 --out "$out/r.json"
c random-seed-negative "expected a whole number in \[0, 2\^64 - 1\], got '-1'" random --seed -1 --out "$out/r.json"
c random-n-huge        'more than the largest supported N' random --n 99999999999 --out "$out/r.json"
c out-unwritable       '/proc/loosepack-test'         decompress --dim 2 --n 32 --out /proc/loosepack-test
c out-under-a-file     'pair.json/run'                decompress --dim 2 --n 32 --out "$in/pair.json/run"
c resume-nowhere       'resume.*no checkpoint'        decompress --resume "$work/nowhere"
c minimise-tol         'tol.*-1'                      minimise "$in/pair.json" --out "$out/o.json" --tol -1
c minimise-minimiser   'minimiser.*simplex'           minimise "$in/pair.json" --out "$out/o.json" --minimiser simplex
c minimise-out-proc    '--out /proc/o.json'           minimise "$in/pair.json" --out /proc/o.json
c minimise-report-proc '--report /proc/r.json'        minimise "$in/pair.json" --out "$out/o.json" --report /proc/r.json
c minimise-out-folder  'is a folder'                  minimise "$in/pair.json" --out "$out"
c minimise-phi-high    'phi must lie in .0, 1., got 1.5' minimise "$in/pair.json" --out "$out/o.json" --phi 1.5
c minimise-phi-0       'phi must lie in .0, 1., got 0' minimise "$in/pair.json" --out "$out/o.json" --phi 0
c minimise-phi-nan     'phi must lie in .0, 1., got nan' minimise "$in/pair.json" --out "$out/o.json" --phi nan
c minimise-unjam-neg   'unjammed-energy must be >= 0'   minimise "$in/pair.json" --out "$out/o.json" --unjammed-energy -1
c analyse-json-nowhere "--json $work/nowhere/a.json"  analyse "$in/pair.json" --json "$work/nowhere/a.json"
c analyse-zero-tol     'zero-tol'                     analyse "$in/pair.json" --zero-tol -1
c analyse-rank-tol-inf "rank-tol.*expected a finite number, got 'inf'" analyse "$in/pair.json" --rank-tol inf
c analyse-rank-tol-nan "rank-tol.*expected a finite number, got 'nan'" analyse "$in/pair.json" --rank-tol nan
c analyse-moduli-loose 'no elastic constants: the state is not balanced: max residual [0-9.e+]+ of the mean normal force, above 1e-6' analyse "$scenes/s2d_086.json" --moduli
c analyse-moduli-mu    'no elastic constants: the state is frictional \(mu = 0.5\)' analyse "$scenes/f2d_mu0.5.json" --moduli
c shear-step-0         'strain-step must be a finite number > 0, got 0' shear "$in/pair.json" --strain-step 0 --out "$out/run"
c shear-step-neg       'strain-step must be a finite number > 0, got -0.01' shear "$in/pair.json" --strain-step -0.01 --out "$out/run"
c shear-step-nan       'strain-step must be a finite number > 0, got nan' shear "$in/pair.json" --strain-step nan --out "$out/run"
c shear-step-big       'strain-step must be at most 0.5' shear "$in/pair.json" --strain-step 0.7 --out "$out/run"
c shear-max-0          'max-strain must be a finite number > 0, got 0' shear "$in/pair.json" --max-strain 0 --out "$out/run"
c shear-max-inf        'max-strain must be a finite number > 0, got inf' shear "$in/pair.json" --max-strain inf --out "$out/run"
c shear-drop-neg       'event-drop must be a finite number >= 0, got -1' shear "$in/pair.json" --event-drop -1 --out "$out/run"
c shear-minimiser      'minimiser.*simplex'           shear "$in/pair.json" --minimiser simplex --out "$out/run"
c shear-no-out         'shear needs --out'            shear "$in/pair.json"
c shear-no-state       'shear needs a STATE'          shear --out "$out/run"
c shear-resume-none    "--resume $out: no checkpoint.json" shear --resume "$out"
c shear-resume-flag    'do not pass --strain-step'    shear --resume "$out" --strain-step 0.1
c compress-neg         'pressure must be a finite number > 0, got -0.001' compress "$in/pair.json" --pressure -1e-3 --out "$out/run"
c compress-nan         'pressure must be a finite number > 0, got nan' compress "$in/pair.json" --pressure nan --out "$out/run"
c compress-zero        'pressure must be a finite number > 0, got 0' compress "$in/pair.json" --pressure 0 --out "$out/run"
c compress-list        "--pressures: 'x' is not a finite pressure" compress "$in/pair.json" --pressures 1e-3,x --out "$out/run"
c compress-list-up     '--pressures must decrease'    compress "$in/pair.json" --pressures 1e-4,1e-3 --out "$out/run"
c compress-sweep       'pressure-sweep must be PMAX:PMIN:PER_DECADE' compress "$in/pair.json" --pressure-sweep 1e-2:1e-6 --out "$out/run"
c compress-sweep-order 'PMAX > PMIN > 0'              compress "$in/pair.json" --pressure-sweep 1e-6:1e-2:4 --out "$out/run"
c compress-two         'excludes'                     compress "$in/pair.json" --pressure 1e-3 --pressures 1e-3 --out "$out/run"
c compress-none        'needs --pressure, --pressures or --pressure-sweep' compress "$in/pair.json" --out "$out/run"
c compress-no-state    'needs a STATE or --random'    compress --pressure 1e-3 --out "$out/run"
c compress-state-dim   '--dim sets the random start: it goes with --random' compress "$in/pair.json" --dim 3 --pressure 1e-3 --out "$out/run"
c compress-tol         'pressure-tol must lie in .0, 1., got 2' compress "$in/pair.json" --pressure 1e-3 --pressure-tol 2 --out "$out/run"
c compress-no-out      'compress needs --out'         compress "$in/pair.json" --pressure 1e-3
c compress-resume-none "--resume $out: no checkpoint.json" compress --resume "$out"
c export-xyz-proc      '--xyz /proc/o.xyz'            export "$in/pair.json" --xyz /proc/o.xyz
c export-no-xyz        '--xyz'                        export "$in/pair.json"
c dump-unwritable      '--dump /proc/o.dump'          decompress --dim 2 --n 32 --out "$out/run" --dump /proc/o.dump
c dump-is-run-file     "that is the run's own trace.csv" decompress --dim 2 --n 32 --out "$out/run" --dump "$out/run/trace.csv"
c dump-is-run-folder   'that is the run folder'       decompress --dim 2 --n 32 --out "$out/run" --dump "$out/run"

# --- convert: formats by extension, its flags, and the LAMMPS data and extended-XYZ readers
# (one damaged file each; the full catalogue is in tests/test_file_formats.cpp)
# d NAME PATTERN EXT TEXT: TEXT (printf escapes) converted from $in/NAME.EXT into JSON.
d() {
  local name=$1 pattern=$2 ext=$3
  printf "$4" >"$in/$name.$ext"
  c "$name" "$pattern" convert "$in/$name.$ext" "$out/o.json"
}
head='t\n\n2 atoms\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n\nAtoms # sphere\n\n'
xyz='2\nLattice="4 0 0 0 4 0 0 0 4" Properties=species:S:1:pos:R:3:radius:R:1\n'
c convert-unknown-out  "unknown extension '.foo'.*known: .json" convert "$in/pair.json" "$out/o.foo"
c convert-unknown-in   "unknown extension '.txt'"     convert "$in/pair.txt" "$out/o.json"
c convert-no-extension 'no extension'                 convert "$in/pair" "$out/o.json"
c convert-dump-input   'dumps are written, not read'  convert "$in/run.dump" "$out/o.json"
c convert-out-proc     'output /proc/o.data'          convert "$in/pair.json" /proc/o.data
mkdir -p "$in/folder.json"
c convert-out-folder   'folder.json: is a folder'     convert "$in/pair.json" "$in/folder.json"
c convert-missing      'missing.data: no such file'   convert "$in/missing.data" "$out/o.json"
c convert-dim-4        '--dim must be 2 or 3, got 4'  convert "$in/pair.json" "$out/o.data" --dim 4
c convert-dim-state    '--dim 3: .*pair.json is a 2D state' convert "$in/pair.json" "$out/o.data" --dim 3
c convert-mu-negative  '--mu must be >= 0, got -1'    convert "$in/pair.json" "$out/o.data" --mu -1
c convert-mu-nan       "--mu.*'nan'"                  convert "$in/pair.json" "$out/o.data" --mu nan
c convert-kt-negative  '--kt-ratio must be >= 0, got -2' convert "$in/pair.json" "$out/o.data" --kt-ratio -2
c convert-no-positional 'output'                      convert "$in/pair.json"
d data-no-atoms        'no Atoms section'             data "t\n\n2 atoms\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n"
d data-no-count        'no atom count'                data "t\n\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n\nAtoms\n\n1 1 1 1 1 1 1\n"
d data-count-short     'ends after 1 of the 2 atoms'  data "${head}1 1 1 1 1 1 1\n"
d data-few-fields      'line 11: 6 fields, expected 7' data "${head}1 1 1 1 1 1 1\n2 1 1 1 2 1\n"
d data-diameter        "line 11: the diameter of atom 2 is '-1'" data "${head}1 1 1 1 1 1 1\n2 1 -1 1 2 1 1\n"
d data-nan             "line 10: y of atom 1 is 'nan'" data "${head}1 1 1 1 1 nan 1\n2 1 1 1 2 1 1\n"
d data-repeated-id     'atom id 1 appears twice'      data "${head}1 1 1 1 1 1 1\n1 1 1 1 2 1 1\n"
d data-not-square      'not square.*x extent 4, y extent 5' data "t\n\n2 atoms\n0 4 xlo xhi\n0 5 ylo yhi\n0 4 zlo zhi\n\nAtoms\n\n1 1 1 1 1 1 1\n2 1 1 1 2 1 1\n"
d data-style           "atom_style 'atomic'"          lmp  "t\n\n2 atoms\n0 4 xlo xhi\n0 4 ylo yhi\n0 4 zlo zhi\n\nAtoms # atomic\n\n1 1 1 1 1\n2 1 2 1 1\n"
d xyz-no-radius        'no radius column'             xyz  '2\nLattice="4 0 0 0 4 0 0 0 4" Properties=species:S:1:pos:R:3\nB 1 1 1\nB 2 1 1\n'
d xyz-no-lattice       'no Lattice'                   xyz  '2\nProperties=species:S:1:pos:R:3:radius:R:1\nB 1 1 1 0.5\nB 2 1 1 0.5\n'
d xyz-not-diagonal     'Lattice="4 1 0 0 4 0 0 0 4" is not diagonal' extxyz '2\nLattice="4 1 0 0 4 0 0 0 4" Properties=species:S:1:pos:R:3:radius:R:1\nB 1 1 1 0.5\nB 2 1 1 0.5\n'
d xyz-nan-radius       "line 4: radius of atom 2 is 'nan'" xyz "${xyz}B 1 1 1 0.5\nB 2 1 1 nan\n"
d xyz-fields           'line 3: 4 fields'             xyz  "${xyz}B 1 1 0.5\nB 2 1 1 0.5\n"
d xyz-truncated        'ends after 1 of the 2 atoms'  xyz  "${xyz}B 1 1 1 0.5\n"
d xyz-two-frames       'line 5: more lines than the 2 atoms' xyz "${xyz}B 1 1 1 0.5\nB 2 1 1 0.5\n2\n"
c bench-out-proc       '/proc/bench'                  bench --quick --out /proc/bench
c sweep-seed-negative  "expected a whole number in \[0, 2\^64 - 1\], got '-1'" sweep --seed-list 1,-1 --out "$out/sw" --tasks -
c sweep-seeds-twice    '--seeds excludes --seed-list'   sweep --seed-list 1,2 --seeds 3 --out "$out/sw" --tasks -
c sweep-commit-neg     'commit interval must be >= 0, got -2' sweep --commit-interval -2 --out "$out/sw" --tasks -

# --- state files (the reader is varied: minimise, analyse, export) -----------------------
c state-missing-file   'missing.json: no such file'   minimise "$in/missing.json" --out "$out/o.json"
c state-is-folder      'is a folder'                  analyse "$in" --json "$out/a.json"
c state-empty          'empty.json: not valid JSON'   export "$in/empty.json" --xyz "$out/o.xyz"
s truncated            'truncated.json: not valid JSON' minimise "{$F, \"dim\": 3"
s not-json             'not valid JSON'               analyse   "{$ok2, $two,}"
s nan-literal          'not valid JSON'               export    "{$ok2, \"diameters\": [1, NaN], \"positions\": [[1, 1], [1.9, 1]]}"
s top-level-array      'top level is .*expected a JSON object' minimise "[1, 2]"
s wrong-format         'format is "loosepack-state/2"' export   '{"format": "loosepack-state/2", "dim": 2}'
s missing-positions    'missing field "positions"'    minimise  "{$ok2, \"diameters\": [1, 1]}"
s missing-mu           'missing field "mu"'           analyse   "{$F, \"dim\": 2, \"box\": [10, 10], $two}"
s extra-field          'unknown field "velocities"'   export    "{$ok2, $two, \"velocities\": [[0, 0], [0, 0]]}"
s extra-contact-field  'unknown field "age"'          minimise  "{$ok2, $two, \"contacts\": [{\"i\": 0, \"j\": 1, \"age\": 3}]}"
s duplicate-key        'key "mu" appears twice'       analyse   "{$ok2, \"mu\": 0.5, $two}"
s mu-as-string         'mu is "0.5" \(a string\)'     minimise  "{$F, \"dim\": 2, \"box\": [10, 10], \"mu\": \"0.5\", $two}"
s dim-as-float         'dim is 2.5'                   export    "{$F, \"dim\": 2.5, \"box\": [10, 10], \"mu\": 0, $two}"
s dim-4                'dim is 4'                     analyse   "{$F, \"dim\": 4, \"box\": [10, 10], \"mu\": 0, $two}"
s position-3-in-2d     'positions\[1\] has 3 components, expected 2' minimise "{$ok2, \"diameters\": [1, 1], \"positions\": [[1, 1], [1.9, 1, 0]]}"
s box-3-in-2d          'box has 3 entries, expected 2' export   "{$F, \"dim\": 2, \"box\": [10, 10, 10], \"mu\": 0, $two}"
s box-not-square       'box must be square'           analyse   "{$F, \"dim\": 2, \"box\": [10, 11], \"mu\": 0, $two}"
s box-zero             'box\[0\] is 0'                minimise  "{$F, \"dim\": 2, \"box\": [0, 0], \"mu\": 0, $two}"
s box-negative         'box\[0\] is -10'              export    "{$F, \"dim\": 2, \"box\": [-10, -10], \"mu\": 0, $two}"
s box-inf              "1e999"              analyse   "{$F, \"dim\": 2, \"box\": [1e999, 1e999], \"mu\": 0, $two}"
s diameter-negative    'diameters\[1\] is -1'         minimise  "{$ok2, \"diameters\": [1, -1], \"positions\": [[1, 1], [3, 3]]}"
s diameter-zero        'diameters\[0\] is 0'          export    "{$ok2, \"diameters\": [0, 1], \"positions\": [[1, 1], [3, 3]]}"
s diameter-null        'diameters\[0\] is null'       analyse   "{$ok2, \"diameters\": [null, 1], \"positions\": [[1, 1], [3, 3]]}"
s one-particle         'diameters has 1 entry'        minimise  "{$ok2, \"diameters\": [1], \"positions\": [[1, 1]]}"
s count-mismatch       'positions has 1 entry but diameters has 2' export "{$ok2, \"diameters\": [1, 1], \"positions\": [[1, 1]]}"
s position-inf         "'-1e999'"                     analyse   "{$ok2, \"diameters\": [1, 1], \"positions\": [[1, 1], [-1e999, 1]]}"
s position-far-away    'positions\[1\]\[1\] is 1e\+300' minimise "{$ok2, \"diameters\": [1, 1], \"positions\": [[1, 1], [1, 1e300]]}"
s mu-negative          'mu is -0.5'                   export    "{$F, \"dim\": 2, \"box\": [10, 10], \"mu\": -0.5, $two}"
s kn-zero              'kn is 0'                      minimise  "{$ok2, \"kn\": 0, $two}"
s contact-out-of-range 'contacts\[0\].j is 7'         analyse   "{$ok2, $two, \"contacts\": [{\"i\": 0, \"j\": 7}]}"
s contact-negative     'contacts\[0\].i is -1'        minimise  "{$ok2, $two, \"contacts\": [{\"i\": -1, \"j\": 1}]}"
s contact-self         'i = j = 1'                    export    "{$ok2, $two, \"contacts\": [{\"i\": 1, \"j\": 1}]}"
s contact-reversed     'i = 1 > j = 0'                analyse   "{$ok2, $two, \"contacts\": [{\"i\": 1, \"j\": 0}]}"
s contact-duplicate    'repeats contacts\[0\]'        minimise  "{$ok2, $two, \"contacts\": [{\"i\": 0, \"j\": 1}, {\"i\": 0, \"j\": 1}]}"
s contact-apart        'do not overlap'               analyse   "{$ok2, \"diameters\": [1, 1], \"positions\": [[1, 1], [5, 5]], \"contacts\": [{\"i\": 0, \"j\": 1}]}"
s contact-spring-3d    'contacts\[0\].spring has 3 components' export "{$F, \"dim\": 2, \"box\": [10, 10], \"mu\": 0.5, $two, \"contacts\": [{\"i\": 0, \"j\": 1, \"spring\": [0, 0, 0]}]}"
s contact-sliding-text 'sliding is "yes"'             minimise  "{$ok2, $two, \"contacts\": [{\"i\": 0, \"j\": 1, \"sliding\": \"yes\"}]}"
s analyse-no-contacts  'no contacts'                  analyse   "{$ok2, \"diameters\": [1, 1], \"positions\": [[1, 1], [5, 5]]}"
s analyse-all-rattlers 'rattler'                      analyse   "{$ok2, $two}"

# --- checkpoints: a finished 2D N = 32 run, copied and damaged; resume must refuse it and
# leave the run folder as it was.
base="$work/base"
"$bin" decompress --dim 2 --n 32 --seed 5 --out "$base" --quiet >/dev/null 2>&1 || fail "setup run failed"
# r NAME PATTERN PYTHON: a copy of the run whose checkpoint PYTHON damages (it edits ck, the
# checkpoint's JSON, or sets text, its raw text). The copies are made in one python run.
names=() patterns=() edits=()
r() { names+=("$1"); patterns+=("$2"); edits+=("$3"); }
r ck-truncated      'checkpoint.json: not valid JSON' 'text = json.dumps(ck)[:500]'
r ck-format         'not a loosepack-checkpoint'      'ck["format"] = "other/1"'
r ck-n-negative     'n must be at least 2, got -3'    'ck["config"]["n"] = -3'
r ck-dim            'dim must be 2 or 3, got 7'       'ck["config"]["dim"] = 7'
r ck-n-vs-state     'state has 32 particles'          'ck["config"]["n"] = 40'
r ck-n-huge         'needs about .*available'         'ck["config"]["n"] = 2000000000'
r ck-state-diameter 'diameters\[3\] is -1'            'ck["state"]["diameters"][3] = -1'
r ck-trace-type     'trace'                           'ck["progress"]["trace"] = "none"'

python3 - "$base" "$work" "${names[@]}" -- "${edits[@]}" <<'PY' || fail "could not damage the checkpoints"
import json, shutil, sys
base, work, rest = sys.argv[1], sys.argv[2], sys.argv[3:]
cut = rest.index("--")
for name, edit in zip(rest[:cut], rest[cut + 1:]):
    folder = f"{work}/{name}"
    shutil.copytree(base, folder)
    env = {"ck": json.load(open(f"{folder}/checkpoint.json")), "text": None, "json": json}
    exec(edit, env)
    open(f"{folder}/checkpoint.json", "w").write(env["text"] if env["text"] is not None else json.dumps(env["ck"]))
PY
for k in "${!names[@]}"; do
  name=${names[$k]} dir="$work/${names[$k]}"
  before=$(snapshot "$dir")
  timeout 20 "$bin" decompress --resume "$dir" --quiet >"$work/stdout" 2>"$work/err"
  got=$?
  read -r -d '' message <"$work/err"
  if [ "$got" -ne 2 ]; then
    fail "$name: resume exited $got, expected 2: ${message:0:300}"
  elif ! [[ $message =~ ${patterns[$k]} ]]; then
    fail "$name: stderr does not match '${patterns[$k]}': ${message:0:300}"
  elif [ "$before" != "$(snapshot "$dir")" ]; then
    fail "$name: resume changed the run folder"
  else
    pass
  fi
done

finish cli_bad_input_test
