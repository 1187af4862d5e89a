% library(lists) for doorlog: load with  :- use_module(library(lists)).
%
% Plain clauses only: no cut, no if-then-else.  Where SWI-Prolog commits with
% a cut, these definitions guard the alternative clause with \+ instead, so
% they give the same answers under doorlog's tabled (set-of-answers) engine.
% It offers what ProbLog 2.3's library(lists) exports, with ProbLog's argument
% orders where they differ from SWI-Prolog (max_member(List, Max)), plus
% make_list/3, zip/3, unzip/3 (which ProbLog defines there too) and sumlist/2.
% It also loads library(apply) (include/3, exclude/3, partition/4, maplist/N,
% foldl/N ...): ProbLog keeps those in apply, doorlog's lists offered them
% before apply existed, and programs written for either keep working.  Not
% here: ProbLog's enum_groups/3,4, which are written in Python.  Helper
% predicates are prefixed lists_ to stay out of the way of user code.

:- use_module(library(apply)).

% --- membership --------------------------------------------------------------

% member(?X, ?List): X is an element of List (one answer per matching element).
member(X, [X|_]).
member(X, [_|T]) :- member(X, T).

% memberchk(?X, +List): X unifies with an element of List; only the first
% element that unifies counts, as with SWI's member/2 plus a cut.
memberchk(X, List) :- lists_first_match(List, X).

lists_first_match([E|_], X) :- X = E.
lists_first_match([E|T], X) :- \+ X = E, lists_first_match(T, X).

% nextto(?X, ?Y, ?List): Y directly follows X in List.
nextto(X, Y, [X, Y|_]).
nextto(X, Y, [_|T]) :- nextto(X, Y, T).

% --- building and taking apart -------------------------------------------------

% append(?L1, ?L2, ?L3): L3 is L1 followed by L2.
append([], L, L).
append([H|T], L, [H|R]) :- append(T, L, R).

% append(+ListOfLists, ?List): List is the concatenation of ListOfLists.
% Each list is split off the front of List before the rest is appended, so
% unbound lists split a known List every way (append([A, B], [1, 2]) has
% three answers) and known lists build it; either way the calls end.
append([], []).
append([L|Ls], List) :- append(L, Rest, List), append(Ls, Rest).

% prefix(?Part, ?Whole): Part is a leading part of Whole (ProbLog, SWI).
prefix(Part, Whole) :- append(Part, _, Whole).

% reverse(+List, ?Reversed).
reverse(List, Reversed) :- lists_reverse(List, [], Reversed).

lists_reverse([], Acc, Acc).
lists_reverse([H|T], Acc, Reversed) :- lists_reverse(T, [H|Acc], Reversed).

% nth0(?Index, ?List, ?Elem) and nth1/3: Elem is at 0- or 1-based Index.
% nth0/4 and nth1/4 also give Rest, the list without that element.
% With Index unbound they enumerate (endlessly on a partial list, as in SWI);
% with Index bound they stop walking the list once past it, so a partial list
% does not make them run forever.
nth0(Index, List, Elem) :- lists_nth(List, 0, Index, Elem, _).
nth1(Index, List, Elem) :- lists_nth(List, 1, Index, Elem, _).
nth0(Index, List, Elem, Rest) :- lists_nth(List, 0, Index, Elem, Rest).
nth1(Index, List, Elem, Rest) :- lists_nth(List, 1, Index, Elem, Rest).

lists_nth([H|T], Index, Index, H, T).
lists_nth([H|T], I, Index, Elem, [H|Rest]) :-
    ( var(Index) ; integer(Index), I < Index ),
    I1 is I + 1,
    lists_nth(T, I1, Index, Elem, Rest).

% last(?List, ?Last): Last is the last element of List.
last([X], X).
last([_, Y|T], Last) :- last([Y|T], Last).

% make_list(+N, ?X, ?List): List holds N copies of X (ProbLog).
make_list(0, _, []).
make_list(N, X, [X|T]) :- N > 0, N1 is N - 1, make_list(N1, X, T).

% numlist(+Low, +High, ?List): List is [Low, Low+1, ..., High]; fails if Low > High.
% Integer bounds take one builtin step, which gives what the clauses give.
numlist(Low, High, List) :-
    ( integer(Low), integer(High) -> '$numlist'(Low, High, List)
    ; lists_numlist(Low, High, List) ).

lists_numlist(Low, Low, [Low]).
lists_numlist(Low, High, [Low|Rest]) :-
    Low < High, Low1 is Low + 1, lists_numlist(Low1, High, Rest).

% same_length(?L1, ?L2): the lists have the same length (enumerates lengths
% if both are open).
same_length([], []).
same_length([_|Xs], [_|Ys]) :- same_length(Xs, Ys).

% proper_length(@List, ?N): List is a proper list (not partial) of length N.
proper_length(List, N) :- lists_proper(List), length(List, N).

lists_proper(L) :- L == [].
lists_proper(L) :- nonvar(L), L = [_|T], lists_proper(T).

% unzip(?Pairs, ?Xs, ?Ys) and zip(?Xs, ?Ys, ?Pairs): lists of (X,Y) tuples,
% as in ProbLog.
unzip([], [], []).
unzip([(X, Y)|T], [X|Xs], [Y|Ys]) :- unzip(T, Xs, Ys).

zip(Xs, Ys, Pairs) :- unzip(Pairs, Xs, Ys).

% flatten(+Nested, ?Flat): Flat holds the non-list leaves of Nested in order
% (an unbound leaf counts as a leaf).  Built with append/3 instead of a
% difference list so that answers are ground whenever the input is.
flatten(Nested, Flat) :- lists_flatten(Nested, Flat).

lists_flatten(X, [X]) :- var(X).
lists_flatten(X, []) :- X == [].
lists_flatten(X, Flat) :-
    nonvar(X), X = [H|T],
    lists_flatten(H, FlatH),
    lists_flatten(T, FlatT),
    append(FlatH, FlatT, Flat).
lists_flatten(X, [X]) :- nonvar(X), X \= [], X \= [_|_].

% --- selecting and deleting -----------------------------------------------------

% select(?X, ?List, ?Rest): Rest is List without one occurrence of X.
select(X, [X|T], T).
select(X, [H|T], [H|R]) :- select(X, T, R).

% selectchk(?X, +List, ?Rest): like select/3 for the first matching element only.
selectchk(X, List, Rest) :- lists_select_first(List, X, Rest).

lists_select_first([E|T], X, T) :- X = E.
lists_select_first([E|T], X, [E|R]) :- \+ X = E, lists_select_first(T, X, R).

% select(?X, ?Xs, ?Y, ?Ys): Ys is Xs with one element X replaced by Y, the
% rest equal (SWI's meaning; ProbLog's clauses leave the rest of Ys open).
select(X, [X|T], Y, [Y|T]).
select(X, [H|T], Y, [H|R]) :- select(X, T, Y, R).

% selectchk(?X, +Xs, ?Y, ?Ys): select/4 for the first position where X and Y fit.
selectchk(X, [E|T], Y, [F|T]) :- X = E, Y = F.
selectchk(X, [E|T], Y, [F|R]) :-
    \+ (X = E, Y = F, R = T),
    E = F,
    selectchk(X, T, Y, R).

% delete(+List, @Elem, -Rest): Rest is List without every element that
% unifies with Elem (tested without binding, as in SWI).
delete([], _, []).
delete([H|T], Elem, Rest) :- \+ H \= Elem, delete(T, Elem, Rest).
delete([H|T], Elem, [H|Rest]) :- H \= Elem, delete(T, Elem, Rest).

% subtract(+Set, +Delete, -Rest): the elements of Set that are not in Delete
% (membership by memberchk/2, as in SWI).
subtract([], _, []).
subtract([H|T], Delete, Rest) :- memberchk(H, Delete), subtract(T, Delete, Rest).
subtract([H|T], Delete, [H|Rest]) :- \+ memberchk(H, Delete), subtract(T, Delete, Rest).

% intersection(+Set1, +Set2, -Set3), union/3, subset(+Sub, +Set): with
% membership by memberchk/2, as in ProbLog and SWI.
intersection([], _, []).
intersection([X|T], Set2, [X|R]) :- memberchk(X, Set2), intersection(T, Set2, R).
intersection([X|T], Set2, R) :- \+ memberchk(X, Set2), intersection(T, Set2, R).

union([], Set2, Set2).
union([X|T], Set2, R) :- memberchk(X, Set2), union(T, Set2, R).
union([X|T], Set2, [X|R]) :- \+ memberchk(X, Set2), union(T, Set2, R).

subset([], _).
subset([X|T], Set) :- memberchk(X, Set), subset(T, Set).

% is_set(@List): List holds no two elements that are equal (==).
is_set(List) :- list_to_set(List, Set), same_length(List, Set).

% list_to_set(+List, ?Set): List without duplicates (by ==), first occurrences kept.
list_to_set(List, Set) :- lists_dedup(List, [], Set).

lists_dedup([], _, []).
lists_dedup([H|T], Seen, Set) :- lists_seen(H, Seen), lists_dedup(T, Seen, Set).
lists_dedup([H|T], Seen, [H|Set]) :- \+ lists_seen(H, Seen), lists_dedup(T, [H|Seen], Set).

lists_seen(X, [Y|_]) :- X == Y.
lists_seen(X, [_|T]) :- lists_seen(X, T).

% permutation(?Xs, ?Ys): Ys is a permutation of Xs.  Either side may be the
% proper list; the lengths are matched first so the other side is bounded.
permutation(Xs, Ys) :- same_length(Xs, Ys), lists_permutation(Xs, Ys).

lists_permutation([], []).
lists_permutation(Xs, [Y|Ys]) :- select(Y, Xs, Rest), lists_permutation(Rest, Ys).

% --- numbers and extremes ------------------------------------------------------------

% sum_list(+List, ?Sum) and its old name sumlist/2; the empty sum is 0.
% A proper list of numbers takes one builtin step, which gives what the clauses give.
sum_list(List, Sum) :-
    ( '$sum_numbers'(List, Total) -> Sum = Total ; lists_sum(List, 0, Sum) ).
sumlist(List, Sum) :- sum_list(List, Sum).

lists_sum([], Sum, Sum).
lists_sum([X|Xs], Acc, Sum) :- Acc1 is Acc + X, lists_sum(Xs, Acc1, Sum).

% max_list(+List, ?Max) and min_list/2: the largest (smallest) element by
% arithmetic comparison; on ties the later element wins, as in ProbLog.
% They fail on the empty list.
max_list([X|Xs], Max) :- lists_max(Xs, X, Max).

lists_max([], Max, Max).
lists_max([X|Xs], M, Max) :- M > X, lists_max(Xs, M, Max).
lists_max([X|Xs], M, Max) :- M =< X, lists_max(Xs, X, Max).

min_list([X|Xs], Min) :- lists_min(Xs, X, Min).

lists_min([], Min, Min).
lists_min([X|Xs], M, Min) :- M < X, lists_min(Xs, M, Min).
lists_min([X|Xs], M, Min) :- M >= X, lists_min(Xs, X, Min).

% max_member(+List, ?Max) and min_member/2: the largest (smallest) element in
% the standard order of terms.  NOTE the argument order is ProbLog's, the
% reverse of SWI-Prolog's max_member(Max, List).
max_member([X|Xs], Max) :- lists_max_member(Xs, X, Max).

lists_max_member([], Max, Max).
lists_max_member([X|Xs], M, Max) :- M @> X, lists_max_member(Xs, M, Max).
lists_max_member([X|Xs], M, Max) :- M @=< X, lists_max_member(Xs, X, Max).

min_member([X|Xs], Min) :- lists_min_member(Xs, X, Min).

lists_min_member([], Min, Min).
lists_min_member([X|Xs], M, Min) :- M @< X, lists_min_member(Xs, M, Min).
lists_min_member([X|Xs], M, Min) :- M @>= X, lists_min_member(Xs, X, Min).

% --- probabilistic choice (ProbLog) ---------------------------------------------------

% select_uniform(+ID, +Values, ?Value, ?Rest): choose one element of Values,
% each with probability 1/N; Rest is the others.  Calls with the same ID and
% Values make the same choice.
select_uniform(ID, Values, Value, Rest) :-
    length(Values, N),
    N > 0,
    W is 1 / N,
    make_list(N, W, Weights),
    select_weighted(ID, Weights, Values, Value, Rest).

% select_weighted(+ID, +Weights, +Values, ?Value, ?Rest): choose an element
% with probability proportional to its weight.  Walking the list, element i
% is taken with probability W_i / (W_i + ... + W_n), else passed over; the
% last element is taken outright, so rounding cannot lose probability mass.
select_weighted(ID, Weights, Values, Value, Rest) :-
    sum_list(Weights, Total),
    Total > 0,
    lists_choose(ID, Total, Weights, Values, Value, Rest).

% select_weighted(+ID, +WeightedValues, ?Value, ?Rest): the same with a list
% of (Weight, Value) tuples.
select_weighted(ID, WeightedValues, Value, Rest) :-
    unzip(WeightedValues, Weights, Values),
    select_weighted(ID, Weights, Values, Value, Rest).

% One independent choice per (ID, probability, remaining list) position.
P::lists_take(_ID, P, _Weights, _X, _Rest).

lists_choose(_, _, [_], [X], X, []).
lists_choose(ID, Total, [W|Ws], [X|Xs], X, Xs) :-
    Xs \= [],
    P is W / Total,
    lists_take(ID, P, Ws, X, Xs).
lists_choose(ID, Total, [W|Ws], [X|Xs], Value, [X|Rest]) :-
    Xs \= [],
    P is W / Total,
    \+ lists_take(ID, P, Ws, X, Xs),
    Total1 is Total - W,
    lists_choose(ID, Total1, Ws, Xs, Value, Rest).
