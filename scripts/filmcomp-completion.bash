# Bash completion for filmcomp: its commands, each command's options and their values, scene
# files and node types. Installed as share/bash-completion/completions/filmcomp; or, from a
# checkout, `source scripts/filmcomp-completion.bash`.
#
# What a command takes is read from its usage, `filmcomp COMMAND --help` (asked once per shell
# and kept), never listed here, so the two cannot drift apart. The usage keeps a layout for this:
# an option's line starts with two spaces and the option's spellings, then the value it takes
# (a placeholder such as FILE, or choices such as bar|lines|none), then two spaces and its
# description; the usage line gives the command's operand (SCENE, [TYPE...]) after its name; the
# overview (`filmcomp --help`) lists each command on a line starting "  filmcomp ". A value is
# completed by its placeholder: choices as they are, SCENE and FILE as files, DIR as folders,
# TYPE as node types (`filmcomp nodes --names`), COMMAND as commands.

declare -gA _filmcomp_cache

# Sets _filmcomp_text to what `PROGRAM ARGS...` prints, run once per shell (each run of the
# program costs about half a second). Never called in a subshell: the cache must outlive it.
_filmcomp_run() {
    local key="$*"
    [[ -n ${_filmcomp_cache[$key]+set} ]] || _filmcomp_cache[$key]=$("$@" 2>/dev/null)
    _filmcomp_text=${_filmcomp_cache[$key]}
}

# Sets _filmcomp_names to the commands the overview lists after "filmcomp PREFIX" (PREFIX "" or
# "farm ").
_filmcomp_commands() {
    local program=$1 prefix=$2 line word
    _filmcomp_run "$program" --help
    _filmcomp_names=()
    while IFS= read -r line; do
        [[ $line == "  filmcomp $prefix"* ]] || continue
        word=${line#"  filmcomp $prefix"}
        word=${word%% *}
        [[ $word =~ ^[a-z]+$ && " ${_filmcomp_names[*]} " != *" $word "* ]] && _filmcomp_names+=("$word")
    done <<< "$_filmcomp_text"
}

# Adds to COMPREPLY the completions of `cur` for a value called PLACEHOLDER.
_filmcomp_values() {
    local program=$1 placeholder=$2 cur=$3 after=$4
    case $placeholder in
        *'|'*) COMPREPLY+=($(compgen -W "${placeholder//|/ }" -- "$cur")) ;;
        SCENE)
            compopt -o filenames 2>/dev/null
            COMPREPLY+=($(compgen -d -- "$cur") $(compgen -f -X '!*.yaml' -- "$cur") $(compgen -f -X '!*.yml' -- "$cur")) ;;
        FILE*)
            compopt -o filenames 2>/dev/null
            COMPREPLY+=($(compgen -f -- "$cur")) ;;
        DIR)
            compopt -o filenames 2>/dev/null
            COMPREPLY+=($(compgen -d -- "$cur")) ;;
        *TYPE*)
            _filmcomp_run "$program" nodes --names
            COMPREPLY+=($(compgen -W "$_filmcomp_text" -- "$cur")) ;;
        *COMMAND*)
            # `help farm ...` names a farm command.
            local prefix=
            [[ $after == farm ]] && prefix="farm "
            _filmcomp_commands "$program" "$prefix"
            COMPREPLY+=($(compgen -W "${_filmcomp_names[*]}" -- "$cur")) ;;
    esac
}

_filmcomp() {
    local program=$1 cur=${COMP_WORDS[COMP_CWORD]}
    COMPREPLY=()
    if ((COMP_CWORD == 1)); then
        # The program's own flags, which are no command's.
        _filmcomp_commands "$program" ""
        COMPREPLY=($(compgen -W "${_filmcomp_names[*]} --help --version" -- "$cur"))
        return
    fi
    local -a command=("${COMP_WORDS[1]}")
    if [[ ${COMP_WORDS[1]} == farm ]]; then
        if ((COMP_CWORD == 2)); then
            _filmcomp_commands "$program" "farm "
            COMPREPLY=($(compgen -W "${_filmcomp_names[*]} --help" -- "$cur"))
            return
        fi
        command+=("${COMP_WORDS[2]}")
    fi
    _filmcomp_run "$program" "${command[@]}" --help

    # The options: each spelling, and the value it takes ("" for a flag).
    local -A takes=()
    local line spec word value operand
    local -a words
    while IFS= read -r line; do
        if [[ $line == "usage: filmcomp ${command[*]}"* ]]; then
            read -ra words <<< "${line#"usage: filmcomp ${command[*]}"}"
            [[ ${words[0]} == -* || ${words[0]} == '['-* ]] || operand=${words[0]}
        fi
        [[ $line == "  -"* ]] || continue
        spec=${line#  }
        spec=${spec%%  *}
        read -ra words <<< "${spec//,/ }"
        value=
        for word in "${words[@]}"; do [[ $word == -* ]] || value=$word; done
        for word in "${words[@]}"; do [[ $word == -* ]] && takes[$word]=$value; done
    done <<< "$_filmcomp_text"

    # The value of the option before it.
    local prev=${COMP_WORDS[COMP_CWORD-1]}
    if ((COMP_CWORD > ${#command[@]} + 1)) && [[ $prev == -* && -n ${takes[$prev]} ]]; then
        _filmcomp_values "$program" "${takes[$prev]}" "$cur" ""
        return
    fi
    # The operand until it is given (TYPE... repeats, and `help farm` takes a farm command too),
    # then the options.
    local i given=0 last=
    for ((i = ${#command[@]} + 1; i < COMP_CWORD; i++)); do
        word=${COMP_WORDS[i]}
        if [[ $word == -* ]]; then
            [[ -n ${takes[$word]} ]] && ((i++))
        else
            ((given++))
            last=$word
        fi
    done
    local more=0
    [[ $operand == *...* || ($operand == *COMMAND* && $given == 1 && $last == farm) ]] && more=1
    if [[ $cur != -* && -n $operand ]] && ((given == 0 || more)); then
        _filmcomp_values "$program" "$operand" "$cur" "$last"
        return
    fi
    COMPREPLY=($(compgen -W "${!takes[*]}" -- "$cur"))
}

complete -F _filmcomp filmcomp
