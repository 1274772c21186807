package org.tomodem.ij.edit;

import java.util.ArrayList;
import java.util.Collections;
import java.util.List;

import org.tomodem.core.Bead;

/**
 * What one edit did to the ordered bead list: the beads it removed, with their positions in
 * the list before, and the beads it added, with their positions in the list after. Applying
 * it removes the first and inserts the second; undoing it does the reverse, so the list is
 * restored exactly, order included (a saved file after undo is byte-identical to before).
 */
final class Change {
    final List<Bead> removed;
    final int[] removedAt;
    final List<Bead> added;
    final int[] addedAt;

    Change(List<Bead> removed, int[] removedAt, List<Bead> added, int[] addedAt) {
        if (removed.size() != removedAt.length || added.size() != addedAt.length) {
            throw new IllegalArgumentException("change: beads and positions differ in number");
        }
        this.removed = Collections.unmodifiableList(new ArrayList<Bead>(removed));
        this.removedAt = removedAt.clone();
        this.added = Collections.unmodifiableList(new ArrayList<Bead>(added));
        this.addedAt = addedAt.clone();
    }

    void apply(List<Bead> list) {
        replace(list, removed, removedAt, added, addedAt);
    }

    void revert(List<Bead> list) {
        replace(list, added, addedAt, removed, removedAt);
    }

    /** Removes out (at outAt, positions in list now) and inserts in (at inAt, positions afterwards). */
    private static void replace(List<Bead> list, List<Bead> out, int[] outAt, List<Bead> in, int[] inAt) {
        Integer[] order = sortedIndices(outAt);
        for (int i = order.length - 1; i >= 0; i--) {
            int at = outAt[order[i]];
            Bead expected = out.get(order[i]);
            if (at < 0 || at >= list.size() || !list.get(at).equals(expected)) {
                throw new IllegalStateException("the bead list does not hold " + expected + " at position " + at
                        + "; the edit does not apply to it");
            }
            list.remove(at);
        }
        Integer[] insert = sortedIndices(inAt);
        for (Integer i : insert) {
            int at = inAt[i];
            if (at < 0 || at > list.size()) throw new IllegalStateException("position " + at + " is outside the list");
            list.add(at, in.get(i));
        }
    }

    private static Integer[] sortedIndices(final int[] at) {
        Integer[] order = new Integer[at.length];
        for (int i = 0; i < at.length; i++) order[i] = i;
        java.util.Arrays.sort(order, (a, b) -> Integer.compare(at[a], at[b]));
        return order;
    }
}
